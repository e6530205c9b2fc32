// STL (ASCII and binary) -> facets; see stl_reader.hpp.
#include "solver/io/stl_reader.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

#include "solver/error.hpp"

namespace plantdem::io {

namespace {

static_assert(std::endian::native == std::endian::little, "binary STL is little-endian; add a byte swap");

const char* kFix = "re-export the file as STL (ASCII or binary)";

StlFacets read_binary(const std::string& data, const std::string& name) {
  StlFacets out;
  out.binary = true;
  std::uint32_t n = 0;
  std::memcpy(&n, data.data() + 80, 4);
  out.corners.resize(n);
  out.line.assign(n, 0);
  for (std::uint32_t k = 0; k < n; ++k) {
    const char* rec = data.data() + 84 + 50 * static_cast<size_t>(k);
    for (int c = 0; c < 3; ++c) {
      float xyz[3];
      std::memcpy(xyz, rec + 12 + 12 * c, 12);
      for (int i = 0; i < 3; ++i) {
        if (!std::isfinite(xyz[i]))
          throw InputError(name + ": facet " + std::to_string(k), "corner " + std::to_string(c) +
                           " has a non-finite coordinate", kFix);
        out.corners[k][c][i] = xyz[i];
      }
    }
  }
  return out;
}

[[noreturn]] void fail_at(const std::string& name, long line, const std::string& problem) {
  throw InputError(name + ":" + std::to_string(line), problem, kFix);
}

/// Whitespace-separated words of one line.
std::vector<std::string> words(const std::string& line) {
  std::istringstream ss(line);
  std::vector<std::string> w;
  for (std::string s; ss >> s;) w.push_back(s);
  return w;
}

bool parse_number(const std::string& s, double& v) {
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return end && *end == '\0' && end != s.c_str() && std::isfinite(v);
}

StlFacets read_ascii(const std::string& data, const std::string& name) {
  StlFacets out;
  std::istringstream in(data);
  std::string line;
  long lineno = 0;
  // The grammar as a sequence of expected keywords inside a solid.
  enum class State { before_solid, in_solid, facet, vertex, endloop, endfacet, after_solid };
  State st = State::before_solid;
  int corner = 0;
  std::array<dem::Vec3, 3> tri;
  long facet_line = 0;
  auto fail = [&](const std::string& problem) { fail_at(name, lineno, problem); };
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::vector<std::string> w = words(line);
    if (w.empty()) continue;
    const std::string& k = w[0];
    switch (st) {
      case State::before_solid:
      case State::after_solid:
        if (k != "solid") fail("expected 'solid', found '" + k + "'");
        st = State::in_solid;
        break;
      case State::in_solid:
        if (k == "endsolid") {
          st = State::after_solid;
        } else if (k == "facet") {
          facet_line = lineno;
          st = State::facet;
        } else {
          fail("expected 'facet' or 'endsolid', found '" + k + "'");
        }
        break;
      case State::facet:
        if (k != "outer" || w.size() < 2 || w[1] != "loop") fail("expected 'outer loop', found '" + line + "'");
        st = State::vertex;
        corner = 0;
        break;
      case State::vertex: {
        if (k != "vertex" || w.size() != 4) fail("expected 'vertex x y z', found '" + line + "'");
        for (int i = 0; i < 3; ++i) {
          double v;
          if (!parse_number(w[1 + i], v)) fail("vertex coordinate '" + w[1 + i] + "' is not a finite number");
          tri[corner][i] = v;
        }
        if (++corner == 3) st = State::endloop;
        break;
      }
      case State::endloop:
        if (k != "endloop") fail("expected 'endloop' after three vertices, found '" + k + "'");
        st = State::endfacet;
        break;
      case State::endfacet:
        if (k != "endfacet") fail("expected 'endfacet', found '" + k + "'");
        out.corners.push_back(tri);
        out.line.push_back(facet_line);
        st = State::in_solid;
        break;
    }
  }
  if (st == State::before_solid) throw InputError(name, "is empty", kFix);
  if (st != State::after_solid)
    throw InputError(name + ":" + std::to_string(lineno), "ends inside a solid (no 'endsolid'): the file is truncated",
                     kFix);
  return out;
}

}  // namespace

StlFacets read_stl(const std::filesystem::path& file) {
  const std::string name = file.string();
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(name, "cannot be opened", "check the path (relative paths start at the scenario's folder)");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string data = ss.str();
  StlFacets out;
  bool binary = false;
  if (data.size() >= 84) {
    std::uint32_t n = 0;
    std::memcpy(&n, data.data() + 80, 4);
    binary = data.size() == 84 + 50 * static_cast<std::uint64_t>(n);
  }
  const size_t first = data.find_first_not_of(" \t\r\n");
  // ASCII is text: a binary file whose header starts with "solid" still holds control bytes.
  const bool text = std::none_of(data.begin(), data.end(), [](char ch) {
    const auto u = static_cast<unsigned char>(ch);
    return u < 0x20 && u != '\t' && u != '\n' && u != '\r' && u != '\f' && u != '\v';
  });
  const bool ascii = text && first != std::string::npos && data.compare(first, 5, "solid") == 0;
  if (binary) {
    out = read_binary(data, name);
  } else if (ascii) {
    out = read_ascii(data, name);
  } else if (data.size() < 84) {
    throw InputError(name, "is " + std::to_string(data.size()) + " bytes: too short for a binary STL and not ASCII "
                     "(text starting with 'solid')", kFix);
  } else {
    std::uint32_t n = 0;
    std::memcpy(&n, data.data() + 80, 4);
    throw InputError(name, "binary STL truncated or corrupt: the header announces " + std::to_string(n) +
                     " facets (" + std::to_string(84 + 50 * static_cast<std::uint64_t>(n)) + " bytes) but the file has " +
                     std::to_string(data.size()) + " bytes", kFix);
  }
  if (out.corners.empty()) throw InputError(name, "holds no facets", "export the geometry's surface as triangles");
  return out;
}

std::string stl_facet_where(const std::filesystem::path& file, const StlFacets& stl, int k) {
  if (!stl.binary && k >= 0 && k < static_cast<int>(stl.line.size()))
    return file.string() + ":" + std::to_string(stl.line[static_cast<size_t>(k)]);
  return file.string() + ": facet " + std::to_string(k) + " (of " + std::to_string(stl.corners.size()) + ")";
}

}  // namespace plantdem::io
