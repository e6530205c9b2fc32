#include "calibration/plan.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>

#include "solver/error.hpp"
#include "solver/output_paths.hpp"
#include "support/format.hpp"
#include "support/toml_strict.hpp"

namespace plantdem::calibration {

namespace fs = std::filesystem;

const char* method_name(Method m) {
  switch (m) {
    case Method::single_factor: return "single_factor";
    case Method::plackett_burman: return "plackett_burman";
    case Method::steepest_ascent: return "steepest_ascent";
    case Method::bobyqa: return "bobyqa";
  }
  return "?";
}

const char* index_name(IndexKind k) {
  switch (k) {
    case IndexKind::pearson: return "pearson";
    case IndexKind::nrmse: return "nrmse";
    case IndexKind::mix: return "mix";
  }
  return "?";
}

double IndexSpec::value(double r_c, double r_l, double nrmse_c, double nrmse_l) const {
  const double r = 0.5 * (r_c + r_l), e = 0.5 * (nrmse_c + nrmse_l);
  switch (kind) {
    case IndexKind::pearson: return r;
    case IndexKind::nrmse: return -e;
    case IndexKind::mix: return weight_pearson * r - weight_nrmse * e;
  }
  return r;
}

std::vector<PlanParam> table4_params(const std::vector<ParamInfo>& catalogue, const std::string& where) {
  // Paper Table 4's levels and fixed values; fixed X1 read as 8.0e9 (see the header).
  struct Row {
    const char* name;
    const char* unit;
    std::vector<double> levels;
    double fixed;
  };
  const Row rows[] = {{"X1", "N/m^3", {1.0e9, 4.0e9, 6.0e9, 8.0e9, 1.0e10, 1.2e10}, 8.0e9},
                      {"X2", "Pa", {5.0e8, 7.0e8, 9.0e8, 1.1e9, 1.3e9, 1.5e9}, 1.1e9},
                      {"X3", "N/m^3", {5.0e5, 2.5e6, 4.5e6, 6.5e6, 8.5e6, 1.0e7}, 6.5e6},
                      {"X4", "Pa", {1.0e4, 4.0e4, 7.0e4, 1.0e5, 1.3e5, 1.6e5}, 1.0e5},
                      {"X5", "-", {1.0e5, 2.0e6, 4.0e6, 6.0e6, 8.0e6, 1.0e7}, 6.0e6}};
  std::vector<PlanParam> out;
  for (const Row& row : rows) {
    const auto info = std::find_if(catalogue.begin(), catalogue.end(),
                                   [&](const ParamInfo& c) { return c.name == row.name; });
    if (info == catalogue.end())
      throw InputError(
          where,
          "the default plan (Table 4) needs parameter " + std::string(row.name) + ", which this model lacks",
          "list the parameters as [[parameter]] tables");
    PlanParam q;
    q.name = row.name;
    q.unit = row.unit;
    q.levels = row.levels;
    // The catalogue's calibration range, which for X1-X5 spans Table 4's levels.
    q.lower = info->min;
    q.upper = info->max;
    q.fixed = row.fixed;
    q.start = 0.5 * (q.lower + q.upper);
    q.where = "Table 4 (default plan)";
    out.push_back(std::move(q));
  }
  return out;
}

namespace {

toml::table parse(const fs::path& file) {
  std::string why;
  if (!exists_or_why(file, why)) throw InputError(file.string(), why.empty() ? "no such plan file" : why, "check the path");
  try {
    return toml::parse_file(file.string());
  } catch (const toml::parse_error& e) {
    throw InputError(file.string() + ":" + std::to_string(e.source().begin.line),
                     "not valid TOML: " + std::string(e.description()), "fix the syntax at that line");
  }
}

using Reader = support::TomlTable;

/// A plan table: every key it holds must be read (typos are errors); a key's place is
/// "PLAN:LINE [table] key".
Reader section(const fs::path& file, const toml::table& t, const std::string& name) {
  return Reader(t, name, file.string(), support::TomlPlace::line_table_key);
}

/// The plan file's top level: its tables are placed by their line alone.
Reader top_level(const fs::path& file, const toml::table& root) {
  return Reader(root, "", file.string(), support::TomlPlace::line);
}

// The plan's words for a mistyped key.

std::optional<std::string> str(Reader& r, const std::string& k) {
  return r.string(k, "must be a string", "quote the value");
}

std::optional<double> num(Reader& r, const std::string& k) {
  const auto v = r.number(k, "must be a number", "write it in SI units, e.g. 8.0e9");
  if (v && !std::isfinite(*v)) r.fail(k, "must be finite", "write a finite number");
  return v;
}

std::optional<std::vector<double>> nums(Reader& r, const std::string& k) {
  const toml::array* a = r.array(k, "must be an array of numbers", 0, "write e.g. [1.0e9, 4.0e9]");
  if (!a) return std::nullopt;
  std::vector<double> v;
  for (const auto& e : *a) {
    if (!e.is_number()) r.fail(k, "must hold numbers only", "write e.g. [1.0e9, 4.0e9]");
    v.push_back(*e.value<double>());
  }
  return v;
}

std::optional<std::vector<std::string>> strs(Reader& r, const std::string& k) {
  const toml::array* a = r.array(k, "must be an array of strings", 0, "write e.g. [\"bench_0.3.csv\"]");
  if (!a) return std::nullopt;
  std::vector<std::string> v;
  for (const auto& e : *a) {
    if (!e.is_string()) r.fail(k, "must hold strings only", "quote each file name");
    v.push_back(*e.value<std::string>());
  }
  return v;
}

/// Unknown keys are refused (a misspelt key would otherwise be ignored silently).
void finish(const Reader& r, const std::string& known) {
  const std::vector<std::string> unknown = r.unknown_keys();
  if (!unknown.empty())
    r.fail(unknown.front(), "unknown key '" + unknown.front() + "'", "use one of: " + known);
}

/// The top-level table `name` of the plan (an empty one when it is absent and not required).
const toml::table& table_of(Reader& top, const std::string& name, bool required) {
  static const toml::table empty;
  const toml::node* n = top.get(name);
  if (!n) {
    if (required) top.fail(name, "no [" + name + "] table", "add it (see docs/calibration-plan.md)");
    return empty;
  }
  if (!n->is_table()) top.fail(name, "'" + name + "' must be a table", "write it as [" + name + "]");
  return *n->as_table();
}

fs::path resolve(const fs::path& plan, const std::string& p) {
  const fs::path q(p);
  return q.is_absolute() ? q : plan.parent_path() / q;
}

}  // namespace

ModelKind plan_model_kind(const fs::path& file, fs::path* model) {
  const toml::table root = parse(file);
  Reader top = top_level(file, root);
  Reader s = section(file, table_of(top, "model", true), "model");
  const auto f = str(s, "file"), r = str(s, "recipe"), a = str(s, "surrogate");
  const int given = (f ? 1 : 0) + (r ? 1 : 0) + (a ? 1 : 0);
  if (given != 1)
    throw InputError(
        s.where(""), given == 0 ? "names no model" : "names more than one model",
        "give exactly one of file = \"MODEL.h5\", recipe = \"RECIPE.toml\" or surrogate = \"analytic\"");
  if (a) {
    if (*a != "analytic")
      throw InputError(s.where("surrogate"), "'" + *a + "' is not a surrogate", "write surrogate = \"analytic\"");
    return ModelKind::analytic;
  }
  const fs::path p = resolve(file, f ? *f : *r);
  std::string why;  // a name too long for the file system is a bad path too
  if (!exists_or_why(p, why))
    throw InputError(s.where(f ? "file" : "recipe"), "no such file " + p.string() + (why.empty() ? "" : ": " + why),
                     "check the path (relative paths are read from the plan's folder)");
  if (model) *model = p;
  return f ? ModelKind::model_file : ModelKind::recipe;
}

namespace {

/// Only the plan's own tables: a misspelt table name would otherwise be ignored.
void check_tables(Reader& top) {
  for (const char* k : {"model", "measured", "index", "method", "parameter", "output"}) top.has(k);
  const std::vector<std::string> unknown = top.unknown_keys();
  if (!unknown.empty())
    top.fail(unknown.front(), "unknown table '" + unknown.front() + "'",
             "use [model], [measured], [index], [method], [[parameter]] and [output]");
}

/// [model]'s configuration (the model itself is read by plan_model_kind()).
void read_model(Reader s, Plan& plan) {
  str(s, "file"), str(s, "recipe"), str(s, "surrogate");
  if (const auto c = str(s, "config")) {
    if (*c == "quick")
      plan.quick = true;
    else if (*c == "paper")
      plan.quick = false;
    else
      throw InputError(s.where("config"), "'" + *c + "' is not a configuration",
                       "write \"quick\" or \"paper\"");
  }
  finish(s, "file, recipe, surrogate, config");
}

/// [method]: the method and its settings. Returns [method] levels (0: none given), the single-factor
/// default of equal steps over each range.
int read_method(Reader ms, Plan& plan) {
  plan.where_method = ms.where("");
  const auto mname = str(ms, "name");
  if (!mname)
    throw InputError(ms.where(""), "no method name",
                     "write name = \"bobyqa\" (or single_factor, "
                     "plackett_burman, steepest_ascent)");
  if (*mname == "single_factor") plan.method = Method::single_factor;
  else if (*mname == "plackett_burman") plan.method = Method::plackett_burman;
  else if (*mname == "steepest_ascent") plan.method = Method::steepest_ascent;
  else if (*mname == "bobyqa") plan.method = Method::bobyqa;
  else
    throw InputError(ms.where("name"), "'" + *mname + "' is not a method",
                     "use single_factor, plackett_burman, steepest_ascent or bobyqa");
  if (const auto m = num(ms, "steps")) {
    if (plan.method != Method::steepest_ascent)
      throw InputError(ms.where("steps"), "steps is a steepest_ascent setting", "remove it or change the method");
    if (*m < 4 || *m != std::floor(*m))
      throw InputError(ms.where("steps"), "must be a whole number of at least 4 (a cubic fit needs 4 points)",
                       "write e.g. steps = 11 (the paper's m)");
    plan.steps = static_cast<int>(*m);
  }
  if (const auto f = str(ms, "fit")) {
    if (*f != "quadratic" && *f != "cubic")
      throw InputError(ms.where("fit"), "'" + *f + "' is not a fit", "write \"quadratic\" or \"cubic\"");
    plan.fit = *f;
  }
  if (const auto m = num(ms, "max_evaluations")) {
    if (*m < 3 || *m != std::floor(*m))
      throw InputError(ms.where("max_evaluations"), "must be a whole number of at least 3", "write e.g. 60");
    plan.max_evaluations = static_cast<int>(*m);
  }
  if (const auto v = num(ms, "initial_step")) {
    if (!(*v > 0.0 && *v <= 0.5))
      throw InputError(ms.where("initial_step"), "must be in (0, 0.5] (a fraction of each range)", "write e.g. 0.25");
    plan.initial_step = *v;
  }
  if (const auto v = num(ms, "alpha")) {
    if (!(*v > 0.0 && *v < 1.0)) throw InputError(ms.where("alpha"), "must be in (0, 1)", "write e.g. 0.05");
    plan.alpha = *v;
  }
  if (const auto v = num(ms, "flat_threshold")) {
    if (!(*v > 0.0)) throw InputError(ms.where("flat_threshold"), "must be positive", "write e.g. 0.002");
    plan.flat_threshold = *v;
  }
  int default_levels = 0;
  if (const auto v = num(ms, "levels")) {
    if (plan.method != Method::single_factor)
      throw InputError(ms.where("levels"), "levels is a single_factor setting", "remove it or change the method");
    if (*v < 2 || *v != std::floor(*v))
      throw InputError(ms.where("levels"), "must be a whole number of at least 2", "write e.g. levels = 6");
    default_levels = static_cast<int>(*v);
  }
  if (const auto v = num(ms, "threads")) {
    if (*v < 0 || *v != std::floor(*v))
      throw InputError(ms.where("threads"), "must be a whole number >= 0 (0: all cores)", "write e.g. 0");
    plan.threads = static_cast<int>(*v);
  }
  finish(ms, "name, steps, fit, max_evaluations, initial_step, alpha, flat_threshold, levels, threads");
  return default_levels;
}

void read_index(Reader s, Plan& plan) {
  if (const auto k = str(s, "kind")) {
    if (*k == "pearson")
      plan.index.kind = IndexKind::pearson;
    else if (*k == "nrmse")
      plan.index.kind = IndexKind::nrmse;
    else if (*k == "mix")
      plan.index.kind = IndexKind::mix;
    else
      throw InputError(s.where("kind"), "'" + *k + "' is not an index", "write pearson, nrmse or mix");
  }
  const auto wr = num(s, "weight_pearson"), wn = num(s, "weight_nrmse");
  if ((wr || wn) && plan.index.kind != IndexKind::mix)
    throw InputError(s.where(wr ? "weight_pearson" : "weight_nrmse"), "weights belong to kind = \"mix\"",
                     "write kind = \"mix\" or remove the weight");
  if (wr) plan.index.weight_pearson = *wr;
  if (wn) plan.index.weight_nrmse = *wn;
  if (plan.index.weight_pearson < 0 || plan.index.weight_nrmse < 0 ||
      plan.index.weight_pearson + plan.index.weight_nrmse <= 0)
    throw InputError(s.where(""), "weights must be >= 0 and not both 0", "write e.g. weight_pearson = 1.0");
  finish(s, "kind, weight_pearson, weight_nrmse");
}

/// [measured]: the curves, read and checked, and the conditions the plan needs.
void read_measured(Reader s, const fs::path& file, Plan& plan) {
  const auto files = strs(s, "files");
  if (!files || files->empty())
    throw InputError(s.where(""), "names no measured curves", "write files = [\"bench_0.3.csv\", ...]");
  for (const auto& f : *files) {
    const fs::path p = resolve(file, f);
    std::string why;
    if (!exists_or_why(p, why))
      throw InputError(s.where("files"), "no such measured file " + p.string() + (why.empty() ? "" : ": " + why),
                       "check the path (relative paths are read from the plan's folder)");
    plan.measured_files.push_back(p);
    analysis::Recording r = analysis::load_recording(p, "measured");
    if (!r.has("F_C"))
      throw InputError(p.string() + ":" + std::to_string(r.header_line),
                       "no clamping force column (F_C): R_C and NRMSE_C need it",
                       "add an F_C_N column or drop this file from [measured] files");
    plan.measured.push_back(std::move(r));
  }
  std::vector<analysis::PullCondition> have = analysis::conditions_of(plan.measured);
  if (const auto speeds = nums(s, "speeds")) {
    // The plan's conditions: every one must have a measured curve; curves of other speeds are left out.
    std::vector<analysis::PullCondition> want;
    std::vector<analysis::Recording> keep;
    for (double v : *speeds) {
      bool found = false;
      for (const auto& c : have)
        if (std::fabs(c.pull_speed - v) <= 1e-3 * std::fabs(v)) {
          found = true;
          if (std::find(want.begin(), want.end(), c) == want.end()) want.push_back(c);
        }
      if (!found) {
        std::string list;
        for (const auto& c : have) list += (list.empty() ? "" : ", ") + c.label(true);
        throw InputError(s.where("speeds"),
                         "no measured curve at " + support::num(v) + " m/s (the files have " + list + ")",
                         "add a measured CSV whose header says '# pull_speed_m_s = " + support::num(v) +
                             "', or remove the speed");
      }
    }
    for (auto& r : plan.measured)
      if (std::find(want.begin(), want.end(), r.condition) != want.end()) keep.push_back(std::move(r));
    plan.measured = std::move(keep);
    std::sort(want.begin(), want.end());
    have = want;
  }
  plan.conditions = have;
  finish(s, "files, speeds");
}

/// One [[parameter]] table, checked against the catalogue and the method.
PlanParam read_param(Reader s, const std::vector<ParamInfo>& catalogue, const Plan& plan,
                     int default_levels) {
  PlanParam p;
  p.where = s.where("");
  const auto name = str(s, "name");
  if (!name) throw InputError(s.where(""), "parameter without a name", "write name = \"X1\"");
  const auto info =
      std::find_if(catalogue.begin(), catalogue.end(), [&](const ParamInfo& c) { return c.name == *name; });
  if (info == catalogue.end()) {
    std::string list;
    for (const auto& c : catalogue) list += (list.empty() ? "" : ", ") + c.name;
    throw InputError(s.where("name"), "unknown parameter '" + *name + "'", "use one of: " + list);
  }
  for (const auto& q : plan.params)
    if (q.name == *name)
      throw InputError(s.where("name"), "parameter '" + *name + "' given twice", "keep one");
  p.name = info->name;
  p.unit = info->unit;
  const auto lo = num(s, "lower"), hi = num(s, "upper");
  auto levels = nums(s, "levels");
  if (levels && plan.method != Method::single_factor)
    throw InputError(s.where("levels"), "levels are a single_factor setting",
                     "remove them or change the method");
  if (levels) {
    if (levels->size() < 2)
      throw InputError(s.where("levels"), "needs at least 2 levels",
                       "write e.g. levels = [1.0e9, 4.0e9, 8.0e9]");
    p.levels = *levels;
  }
  if (lo && hi) {
    p.lower = *lo, p.upper = *hi;
  } else if (!lo && !hi && !p.levels.empty()) {
    p.lower = *std::min_element(p.levels.begin(), p.levels.end());
    p.upper = *std::max_element(p.levels.begin(), p.levels.end());
  } else {
    throw InputError(s.where(""), "parameter '" + p.name + "' has no " + (lo ? "upper" : "lower") + " bound",
                     "write lower = ... and upper = ... (SI, " + p.unit + ")");
  }
  if (!(p.lower < p.upper))
    throw InputError(s.where("lower"),
                     "parameter '" + p.name + "': lower " + support::num(p.lower) + " is not below upper " +
                         support::num(p.upper),
                     "swap them or widen the range");
  if (p.lower < info->min || p.upper > info->max)
    throw InputError(s.where(p.lower < info->min ? "lower" : "upper"),
                     "parameter '" + p.name + "': range " + support::num(p.lower) + " .. " +
                         support::num(p.upper) + " leaves the physical range " + support::num(info->min) +
                         " .. " + support::num(info->max) + " " + info->unit,
                     "keep the range inside it");
  for (double l : p.levels)
    if (l < p.lower || l > p.upper)
      throw InputError(s.where("levels"), "level " + support::num(l) + " is outside lower .. upper",
                       "move it inside");
  p.fixed = num(s, "fixed").value_or(std::clamp(info->value, p.lower, p.upper));
  if (p.fixed < p.lower || p.fixed > p.upper)
    throw InputError(s.where("fixed"), "fixed " + support::num(p.fixed) + " is outside lower .. upper",
                     "move it inside");
  p.start = num(s, "start").value_or(0.5 * (p.lower + p.upper));
  if (p.start < p.lower || p.start > p.upper)
    throw InputError(s.where("start"), "start " + support::num(p.start) + " is outside lower .. upper",
                     "move it inside");
  if (plan.method == Method::single_factor && p.levels.empty()) {
    if (default_levels == 0)
      throw InputError(
          s.where(""), "parameter '" + p.name + "' has no levels for the single-factor method",
          "write levels = [...] here, or levels = N in [method] for N equal steps over each range");
    for (int k = 0; k < default_levels; ++k)
      p.levels.push_back(p.lower + k * (p.upper - p.lower) / (default_levels - 1));
  }
  finish(s, "name, lower, upper, fixed, start, levels");
  return p;
}

void read_params(Reader& top, const fs::path& file, const std::vector<ParamInfo>& catalogue, Plan& plan,
                 int default_levels) {
  const toml::node* pn = top.get("parameter");
  if (!pn) return;
  const toml::array* arr = pn->as_array();
  if (!arr || !arr->is_array_of_tables())
    top.fail("parameter", "'parameter' must be an array of tables", "write each parameter as [[parameter]]");
  for (const auto& node : *arr)
    plan.params.push_back(
        read_param(section(file, *node.as_table(), "parameter"), catalogue, plan, default_levels));
}

/// What the method can take: the design's capacity and BOBYQA's least budget.
void check_method_capacity(const Plan& plan) {
  if (plan.method == Method::plackett_burman && plan.params.size() > 10)
    throw InputError(plan.where_method,
                     "the 12-run Plackett-Burman design screens at most 10 factors (one column is kept as a dummy "
                     "for the error estimate); the plan has " + std::to_string(plan.params.size()),
                     "drop factors to 10 or fewer, or screen them in two plans");
  if (plan.method == Method::bobyqa && plan.max_evaluations < static_cast<int>(2 * plan.params.size() + 2))
    throw InputError(plan.where_method,
                     "max_evaluations " + std::to_string(plan.max_evaluations) + " is below what BOBYQA needs for " +
                         std::to_string(plan.params.size()) + " parameters (2n + 2 = " +
                         std::to_string(2 * plan.params.size() + 2) + ")",
                     "raise max_evaluations");
}

}  // namespace

Plan load_plan(const fs::path& file, const std::vector<ParamInfo>& catalogue) {
  Plan plan;
  plan.source = file;
  plan.model_kind = plan_model_kind(file, &plan.model);
  const toml::table root = parse(file);
  Reader top = top_level(file, root);
  check_tables(top);
  read_model(section(file, table_of(top, "model", true), "model"), plan);
  // Method first: it decides which parameter keys are needed.
  const int default_levels = read_method(section(file, table_of(top, "method", true), "method"), plan);
  read_index(section(file, table_of(top, "index", false), "index"), plan);
  read_measured(section(file, table_of(top, "measured", true), "measured"), file, plan);
  read_params(top, file, catalogue, plan, default_levels);
  if (plan.params.empty()) {
    if (plan.method != Method::single_factor)
      throw InputError(
          file.string(), "no [[parameter]] to calibrate",
          "add [[parameter]] tables (name, lower, upper); only single_factor has a default (Table 4)");
    plan.params = table4_params(catalogue, file.string());
  }
  check_method_capacity(plan);

  Reader s = section(file, table_of(top, "output", false), "output");
  const auto d = str(s, "dir");
  plan.output = d ? resolve(file, *d) : file.parent_path() / (file.stem().string() + "-calibration");
  finish(s, "dir");
  return plan;
}

}  // namespace plantdem::calibration
