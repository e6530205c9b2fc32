// Strict TOML tables; see toml_strict.hpp for the rationale.
#include "support/toml_strict.hpp"

#include <cmath>

#include "support/error.hpp"
#include "support/format.hpp"

namespace plantdem::support {

TomlTable::TomlTable(const toml::table& t, std::string path, std::string file, TomlPlace place)
    : t_(&t), path_(std::move(path)), file_(std::move(file)), place_(place) {}

std::string TomlTable::where_node(const std::string& dotted_path, const toml::node* n) const {
  return where_node(dotted_path, "", n);
}

std::string TomlTable::where_node(const std::string& table_path, const std::string& key,
                                  const toml::node* n) const {
  const std::string dotted_path = key.empty() ? table_path : table_path.empty() ? key : table_path + "." + key;
  if (places_)
    if (auto it = places_->find(dotted_path); it != places_->end()) return it->second;
  const std::string line =
      n && n->source().begin.line > 0 ? ":" + std::to_string(n->source().begin.line) : "";
  switch (place_) {
    case TomlPlace::key_path:
      return file_ + ": " + dotted_path;
    case TomlPlace::line:
      return file_ + line;
    case TomlPlace::line_table_key:
      return file_ + line + " [" + table_path + "]" + (key.empty() ? "" : " " + key);
  }
  return file_;
}

std::string TomlTable::where(const std::string& key) const {
  const toml::node* n = key.empty() ? t_ : t_->get(key);
  // An absent key is still placed at its table's line.
  if (!n && place_ == TomlPlace::line_table_key) n = t_;
  return where_node(path_, key, n);
}

void TomlTable::fail(const std::string& key, const std::string& problem, const std::string& fix) const {
  throw InputError(where(key), problem, fix);
}

bool TomlTable::has(const std::string& key) {
  used_.insert(key);
  return t_->contains(key);
}

const toml::node* TomlTable::get(const std::string& key) {
  used_.insert(key);
  return t_->get(key);
}

std::optional<double> TomlTable::number(const std::string& key, const std::string& problem,
                                        const std::string& fix) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (auto v = n->value<double>()) return *v;
  fail(key, problem, fix);
}

std::optional<std::int64_t> TomlTable::integer(const std::string& key, const std::string& problem,
                                               const std::string& fix) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (auto v = n->value<std::int64_t>()) return *v;
  fail(key, problem, fix);
}

std::optional<std::int64_t> TomlTable::exact_integer(const std::string& key, const std::string& problem,
                                                     const std::string& fix) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (!n->is_integer()) fail(key, problem, fix);
  return *n->value<std::int64_t>();
}

std::optional<bool> TomlTable::boolean(const std::string& key, const std::string& problem,
                                       const std::string& fix) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (auto v = n->value<bool>()) return *v;
  fail(key, problem, fix);
}

std::optional<std::string> TomlTable::string(const std::string& key, const std::string& problem,
                                             const std::string& fix) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  if (auto v = n->value<std::string>()) return *v;
  fail(key, problem, fix);
}

const toml::array* TomlTable::array(const std::string& key, const std::string& problem, std::size_t size,
                                    const std::string& fix) {
  const toml::node* n = get(key);
  if (!n) return nullptr;
  const toml::array* a = n->as_array();
  if (!a || (size > 0 && a->size() != size)) fail(key, problem, fix);
  return a;
}

std::optional<TomlTable> TomlTable::table(const std::string& key, const std::string& problem,
                                          const std::string& fix) {
  const toml::node* n = get(key);
  if (!n) return std::nullopt;
  const toml::table* t = n->as_table();
  if (!t) fail(key, problem, fix);
  TomlTable sub(*t, dotted(key), file_, place_);
  sub.places_ = places_;
  return sub;
}

std::vector<TomlTable> TomlTable::tables(const std::string& key, const std::string& problem,
                                         const std::string& fix) {
  std::vector<TomlTable> out;
  const toml::node* n = get(key);
  if (!n) return out;
  const toml::array* a = n->as_array();
  if (!a) fail(key, problem, fix);
  for (std::size_t k = 0; k < a->size(); ++k) {
    const toml::table* t = (*a)[k].as_table();
    const std::string p = dotted(key) + "[" + std::to_string(k) + "]";
    if (!t) throw InputError(where_node(p, "", &(*a)[k]), "is not a table", "");
    out.emplace_back(*t, p, file_, place_).places_ = places_;
  }
  return out;
}

std::vector<std::string> TomlTable::keys() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : *t_) out.emplace_back(k.str());
  return out;
}

std::vector<std::string> TomlTable::unknown_keys() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : *t_)
    if (!used_.count(std::string(k.str()))) out.emplace_back(k.str());
  return out;
}

void TomlTable::finish(const std::string& problem, const std::string& fix) const {
  const std::vector<std::string> unknown = unknown_keys();
  if (!unknown.empty()) fail(unknown.front(), problem, fix);
}

toml::table parse_toml_text(const std::string& text, const std::string& file,
                            const std::string& problem_prefix, const std::string& fix) {
  try {
    return toml::parse(text, file);
  } catch (const toml::parse_error& e) {
    throw InputError(file + ":" + std::to_string(e.source().begin.line),
                     problem_prefix + std::string(e.description()), fix);
  }
}

bool Range::contains(double v) const {
  const bool above = std::isinf(lo) || (lo_open ? v > lo : v >= lo);
  const bool below = std::isinf(hi) || (hi_open ? v < hi : v <= hi);
  return !std::isnan(v) && above && below;
}

std::string Range::text() const {
  auto bound = [](double b) { return std::isinf(b) ? std::string(b > 0 ? "inf" : "-inf") : num(b); };
  return std::string(lo_open ? "(" : "[") + bound(lo) + ", " + bound(hi) + (hi_open ? ")" : "]");
}

std::string Range::problem(double v, const std::string& unit) const {
  return "is " + num(v) + (unit.empty() ? "" : " " + unit) + "; allowed range " + text();
}

}  // namespace plantdem::support
