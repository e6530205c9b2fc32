// Scan import and mesh export.
//
// Rationale: every scan enters the project here, so this is where bad input is caught and where the
// file's unit becomes metres (SI inside, units converted at the door). assimp parses the
// mesh formats (STL ascii/binary, OBJ, PLY, OFF); it also returns PLY files without faces (e.g. the
// Stanford `range_grid` scans) as a point mesh, which we keep as a point cloud. Some checks are done
// before assimp sees the file, because assimp's own messages do not name the problem and a damaged
// file can crash or hang it: the format from the extension; a binary STL's triangle count against the
// file size (a truncated download otherwise loads as a partial mesh); an ascii STL's closing
// "endsolid"; a PLY header read to its end_header, and every record it announces found in the data
// (assimp asserts on an ascii PLY cut inside its vertex list and never returns from a header without
// end_header). The .xyz reader is ours (assimp has none).
//
// The geometric sanity checks follow the order a user would fix them: non-finite coordinates, too
// few points, a flat patch (PCA: smallest over largest singular value of the centred points), then the
// unit check (a corm is 5-500 mm in its largest extent: outside that, the unit is likely wrong).
#include "builder/scan_io.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>
#include <vector>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <assimp/Importer.hpp>
#include <assimp/scene.h>

#include "solver/atomic_file.hpp"
#include "solver/error.hpp"
#include "support/format.hpp"

namespace plantdem::builder {

namespace fs = std::filesystem;

namespace {

/// Corm sizes the unit check accepts, mm: from a small sister corm to a very large mother corm.
constexpr double kMinExtentMm = 5.0;
constexpr double kMaxExtentMm = 500.0;
/// A cloud whose smallest principal spread is below this fraction of its largest is a flat patch: a
/// slab thinner than about 0.1 % of its span cannot be a corm (non-dimensional).
constexpr double kFlatRatio = 1e-3;

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// ---- STL pre-check ------------------------------------------------------------------------------

/// An ascii STL ends with "endsolid": a file cut short (a partial download, a full disk) does not, and
/// assimp would read its last facet from whatever the cut left.
void check_ascii_stl_end(const fs::path& file, std::uintmax_t size) {
  std::ifstream in(file, std::ios::binary);
  const std::uintmax_t tail = std::min<std::uintmax_t>(size, 1024);
  in.seekg(static_cast<std::streamoff>(size - tail));
  std::string text(static_cast<std::size_t>(tail), '\0');
  in.read(text.data(), static_cast<std::streamsize>(tail));
  text = lower(text);
  const auto last = text.find_last_not_of(" \t\r\n");
  const auto line = last == std::string::npos ? std::string::npos : text.find_last_of('\n', last);
  const auto start = text.find_first_not_of(" \t\r", line == std::string::npos ? 0 : line + 1);
  if (start == std::string::npos || text.compare(start, 8, "endsolid") != 0)
    throw InputError(file.string(),
                     "ascii STL cut short: it does not end with 'endsolid' (its last facet is incomplete)",
                     "re-export or re-download the scan");
}

/// Decides ascii vs binary and checks a binary STL's length: 80-byte header, uint32 triangle count,
/// then 50 bytes per triangle (12 floats + uint16 attribute).
void check_stl(const fs::path& file, std::uintmax_t size) {
  std::ifstream in(file, std::ios::binary);
  std::array<char, 1024> head{};
  in.read(head.data(), static_cast<std::streamsize>(head.size()));
  const auto got = static_cast<std::size_t>(in.gcount());
  const std::string text(head.data(), got);
  std::uint64_t expected = 0;
  if (got >= 84) {
    std::uint32_t n = 0;
    std::memcpy(&n, head.data() + 80, 4);
    if constexpr (std::endian::native == std::endian::big) n = __builtin_bswap32(n);
    expected = 84 + 50ULL * n;
    if (size == expected) return;  // binary with the right length
  }
  // An ascii STL starts with "solid" and has facets; a binary header may also start with "solid",
  // which is why the word "facet" (or an empty "endsolid") is required as well.
  const auto first = text.find_first_not_of(" \t\r\n");
  const bool solid = first != std::string::npos && lower(text.substr(first, 5)) == "solid";
  if (solid &&
      (lower(text).find("facet") != std::string::npos || lower(text).find("endsolid") != std::string::npos)) {
    check_ascii_stl_end(file, size);
    return;
  }
  if (got < 84) {
    throw InputError(file.string(), "binary STL truncated: " + std::to_string(size) + " bytes, less than the 84-byte header",
                     "re-export or re-download the scan");
  }
  if (size < expected) {
    throw InputError(file.string(),
                     "binary STL truncated: " + std::to_string(size) + " bytes of " + std::to_string(expected) +
                         " for the " + std::to_string((expected - 84) / 50) + " triangles its header announces",
                     "re-export or re-download the scan");
  }
  // Longer than announced: some exporters pad; assimp reads the announced triangles.
}

// ---- PLY pre-check ------------------------------------------------------------------------------

/// One element of a PLY header: its records and, per property, whether it is a list and the sizes in
/// bytes of its (count and) value type.
struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  struct Property {
    bool list = false;
    int count_bytes = 0, value_bytes = 0;
  };
  std::vector<Property> properties;
};

struct PlyHeader {
  std::string format;  ///< "ascii", "binary_little_endian" or "binary_big_endian"
  std::vector<PlyElement> elements;
  std::uint64_t header_bytes = 0;  ///< up to and including the end_header line
  long header_lines = 0;
};

/// Size in bytes of a PLY scalar type, 0 for an unknown name.
int ply_type_bytes(const std::string& t) {
  if (t == "char" || t == "uchar" || t == "int8" || t == "uint8") return 1;
  if (t == "short" || t == "ushort" || t == "int16" || t == "uint16") return 2;
  if (t == "int" || t == "uint" || t == "int32" || t == "uint32" || t == "float" || t == "float32") return 4;
  if (t == "double" || t == "float64") return 8;
  return 0;
}

/// "N vertex, M face": what a header announces, for messages.
std::string ply_announced(const PlyHeader& h) {
  std::string out;
  for (const auto& e : h.elements) out += (out.empty() ? "" : ", ") + std::to_string(e.count) + " " + e.name;
  return out;
}

/// Reads the header up to end_header. A header that never ends (or runs into data) is refused here:
/// assimp searches for end_header without a bound.
PlyHeader read_ply_header(const fs::path& file, std::istream& in) {
  PlyHeader h;
  std::string line;
  const auto bad = [&](const std::string& problem) {
    throw InputError(file.string() + ":" + std::to_string(h.header_lines), problem,
                     "re-export the scan; a PLY header is 'ply', 'format ...', element and property lines, "
                     "then 'end_header'");
  };
  while (std::getline(in, line)) {
    ++h.header_lines;
    h.header_bytes += line.size() + 1;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (h.header_lines == 1) {
      if (word != "ply") bad("not a PLY file: the first line is not 'ply'");
      continue;
    }
    if (word == "end_header") {
      if (h.format.empty()) bad("the PLY header has no format line");
      return h;
    }
    if (word == "comment" || word == "obj_info" || word.empty()) continue;
    if (word == "format") {
      ls >> h.format;
      if (h.format != "ascii" && h.format != "binary_little_endian" && h.format != "binary_big_endian")
        bad("unknown PLY format '" + h.format + "'");
    } else if (word == "element") {
      PlyElement e;
      long long count = -1;
      if (!(ls >> e.name >> count) || count < 0) bad("unreadable element line '" + line + "'");
      e.count = static_cast<std::uint64_t>(count);
      h.elements.push_back(e);
    } else if (word == "property") {
      if (h.elements.empty()) bad("a property line before any element line");
      PlyElement::Property p;
      std::string type, count_type, name;
      ls >> type;
      p.list = type == "list";
      if (p.list) ls >> count_type >> type;
      ls >> name;
      p.value_bytes = ply_type_bytes(type);
      p.count_bytes = p.list ? ply_type_bytes(count_type) : 0;
      if (name.empty() || p.value_bytes == 0 || (p.list && p.count_bytes == 0))
        bad("unreadable property line '" + line + "'");
      h.elements.back().properties.push_back(p);
    } else {
      bad("the PLY header has no end_header line before '" + line.substr(0, 40) + "'");
    }
  }
  bad("the PLY header has no end_header line");
  return h;  // not reached: bad() throws
}

/// Every record of an ascii PLY on its own line, with the values its properties call for (a list's
/// count, then that many values), and no line more than the header announces.
void check_ply_ascii(const fs::path& file, std::istream& in, const PlyHeader& h) {
  long lineno = h.header_lines;
  std::string line;
  const auto cut = [&](const PlyElement& e, std::uint64_t r) {
    throw InputError(file.string(),
                     "ascii PLY cut short: the data ends at " + e.name + " record " + std::to_string(r + 1) +
                         " of " + std::to_string(e.count) + " (the header announces " + ply_announced(h) +
                         ")",
                     "re-export or re-download the scan");
  };
  const auto next_line = [&]() {
    while (std::getline(in, line)) {
      ++lineno;
      if (line.find_first_not_of(" \t\r") != std::string::npos) return true;
    }
    return false;
  };
  for (const auto& e : h.elements)
    for (std::uint64_t r = 0; r < e.count; ++r) {
      if (!next_line()) cut(e, r);
      std::istringstream ls(line);
      std::string tok;
      bool ok = true;
      for (const auto& p : e.properties) {
        long long n = 1;
        if (p.list) {
          char* end = nullptr;
          ok = ok && (ls >> tok) && (n = std::strtoll(tok.c_str(), &end, 10), *end == '\0' && n >= 0);
        }
        for (long long k = 0; ok && k < n; ++k) ok = static_cast<bool>(ls >> tok);
      }
      if (ok && !(ls >> tok)) continue;
      if (in.eof()) cut(e, r);  // the last line, without its end: cut inside it
      throw InputError(file.string() + ":" + std::to_string(lineno),
                       "the line is not a " + e.name + " record as the PLY header describes it ('" +
                           line.substr(0, 60) + "'): a line is damaged, missing or duplicated",
                       "re-export or re-download the scan");
    }
  if (next_line())
    throw InputError(file.string() + ":" + std::to_string(lineno),
                     "data after the last record the PLY header announces (" + ply_announced(h) +
                         "): a line is duplicated or the counts are wrong",
                     "re-export the scan");
}

/// A binary PLY's records fit in the file: fixed-size properties by their size, lists by the count
/// each record stores. The stream stands just after the header.
void check_ply_binary(const fs::path& file, std::istream& in, const PlyHeader& h, std::uintmax_t size) {
  const bool big = h.format == "binary_big_endian";
  const std::uint64_t data = size - std::min<std::uint64_t>(size, h.header_bytes);
  std::uint64_t pos = 0;
  const auto cut = [&](const PlyElement& e, std::uint64_t r) {
    throw InputError(file.string(),
                     "binary PLY cut short: its " + std::to_string(size) + " bytes end inside " + e.name +
                         " record " + std::to_string(r + 1) + " of " + std::to_string(e.count) +
                         " (the header announces " + ply_announced(h) + ")",
                     "re-export or re-download the scan");
  };
  for (const auto& e : h.elements) {
    std::uint64_t fixed = 0;
    bool lists = false;
    for (const auto& p : e.properties) {
      fixed += static_cast<std::uint64_t>(p.list ? p.count_bytes : p.value_bytes);
      lists = lists || p.list;
    }
    if (!lists) {  // all records at once
      if (fixed > 0 && (data - pos) / fixed < e.count) cut(e, (data - pos) / fixed);
      pos += fixed * e.count;
      in.seekg(static_cast<std::streamoff>(h.header_bytes + pos));
      continue;
    }
    std::array<unsigned char, 8> b{};
    for (std::uint64_t r = 0; r < e.count; ++r)
      for (const auto& p : e.properties) {
        const auto count_bytes = static_cast<std::uint64_t>(p.count_bytes);
        const auto value_bytes = static_cast<std::uint64_t>(p.value_bytes);
        if (!p.list) {
          if (data - pos < value_bytes) cut(e, r);
          in.ignore(static_cast<std::streamsize>(value_bytes));
          pos += value_bytes;
          continue;
        }
        if (data - pos < count_bytes) cut(e, r);
        in.read(reinterpret_cast<char*>(b.data()), static_cast<std::streamsize>(count_bytes));
        std::uint64_t n = 0;
        for (std::uint64_t k = 0; k < count_bytes; ++k) n = (n << 8) | b[big ? k : count_bytes - 1 - k];
        pos += count_bytes;
        if ((data - pos) / value_bytes < n) cut(e, r);
        in.ignore(static_cast<std::streamsize>(n * value_bytes));
        pos += n * value_bytes;
      }
  }
}

/// The PLY header is read and the data checked against it before assimp sees the file: assimp asserts
/// on an ascii file cut inside its vertex list and searches without end for a missing end_header.
void check_ply(const fs::path& file, std::uintmax_t size) {
  std::ifstream in(file, std::ios::binary);
  const PlyHeader h = read_ply_header(file, in);
  if (h.format == "ascii")
    check_ply_ascii(file, in, h);
  else
    check_ply_binary(file, in, h, size);
}

// ---- .xyz point clouds --------------------------------------------------------------------------

/// One point per line: "x y z" or "x y z nx ny nz", separated by blanks or commas; '#' starts a comment.
void read_xyz(const fs::path& file, std::vector<Eigen::Vector3d>& pts, std::vector<Eigen::Vector3d>& nrm) {
  std::ifstream in(file);
  std::string line;
  long lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream ls(line);
    std::vector<double> vals;
    std::string tok;
    while (ls >> tok) {
      char* end = nullptr;
      const double v = std::strtod(tok.c_str(), &end);  // strtod also reads "nan"/"inf": checked later
      if (end == tok.c_str() || *end != '\0') {
        throw InputError(file.string() + ":" + std::to_string(lineno), "'" + tok + "' is not a number",
                         "an .xyz line holds x y z [nx ny nz]");
      }
      vals.push_back(v);
    }
    if (vals.empty()) continue;
    if (vals.size() != 3 && vals.size() != 6) {
      throw InputError(file.string() + ":" + std::to_string(lineno),
                       std::to_string(vals.size()) + " numbers on the line", "an .xyz line holds x y z [nx ny nz]");
    }
    pts.emplace_back(vals[0], vals[1], vals[2]);
    if (vals.size() == 6) nrm.emplace_back(vals[3], vals[4], vals[5]);
  }
  if (!nrm.empty() && nrm.size() != pts.size()) {
    throw InputError(file.string(), "normals on " + std::to_string(nrm.size()) + " of " + std::to_string(pts.size()) + " lines",
                     "give normals on every line or on none");
  }
}

/// An OFF file (Geomview's object file format), read here rather than by the importer, whose reader
/// runs past its buffer on a damaged file: an optional "OFF" header word (COFF, NOFF and CNOFF too; the
/// counts may follow it on its line), "vertices faces [edges]", one vertex per line (x y z, then any
/// normal or colour), one face per line (n, then n vertex indices, then any colour). '#' starts a
/// comment. Every count, index and number is checked; polygons are fanned from their first corner.
void read_off(const fs::path& file, std::vector<Eigen::Vector3d>& pts, std::vector<Eigen::Vector3i>& tris) {
  std::ifstream in(file);
  std::string line;
  long lineno = 0;
  const auto bad = [&](const std::string& what) {
    throw InputError(file.string() + ":" + std::to_string(lineno), what,
                     "re-export the scan; an OFF file is 'OFF', 'vertices faces edges', a line per vertex "
                     "(x y z) and a line per face (n i1 .. in)");
  };
  // The tokens of the next line that holds any.
  std::vector<std::string> tok;
  const auto next = [&]() {
    while (std::getline(in, line)) {
      ++lineno;
      if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
      std::istringstream ls(line);
      tok.clear();
      for (std::string t; ls >> t;) tok.push_back(t);
      if (!tok.empty()) return true;
    }
    return false;
  };
  const auto number = [&](const std::string& t) {
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (end == t.c_str() || *end != '\0') bad("'" + t.substr(0, 30) + "' is not a number");
    return v;
  };
  const auto count = [&](const std::string& t, long long hi, const char* what) {
    char* end = nullptr;
    const long long v = std::strtoll(t.c_str(), &end, 10);
    if (end == t.c_str() || *end != '\0' || v < 0 || v > hi)
      bad("'" + t.substr(0, 30) + "' is not a " + what + " in [0, " + std::to_string(hi) + "]");
    return v;
  };
  if (!next()) bad("the file is empty");
  size_t at = 0;
  const std::string head = lower(tok[0]);
  if (head == "off" || head == "coff" || head == "noff" || head == "cnoff") {
    at = 1;
  } else if (head.size() >= 3 && head.compare(head.size() - 3, 3, "off") == 0) {
    bad("'" + tok[0] + "' files (texture or higher-dimension variants) are not read");
  }
  if (at == tok.size()) {  // the counts on a line of their own
    if (!next()) bad("the file ends before the vertex and face counts");
    at = 0;
  }
  if (tok.size() - at < 2) bad("the counts line needs the vertex and face counts");
  // A file far larger than its counts allow is cut or damaged; the counts bound what is reserved.
  const long long max_count = 100000000;
  const long long nv = count(tok[at], max_count, "vertex count");
  const long long nf = count(tok[at + 1], max_count, "face count");
  pts.reserve(static_cast<size_t>(std::min(nv, 1000000LL)));
  for (long long v = 0; v < nv; ++v) {
    if (!next()) bad("the file ends at vertex " + std::to_string(v + 1) + " of " + std::to_string(nv));
    if (tok.size() < 3) bad("a vertex line holds x y z");
    std::vector<double> vals;
    for (const auto& t : tok) vals.push_back(number(t));  // x y z, then any normal or colour
    pts.emplace_back(vals[0], vals[1], vals[2]);
  }
  for (long long f = 0; f < nf; ++f) {
    if (!next()) bad("the file ends at face " + std::to_string(f + 1) + " of " + std::to_string(nf));
    const long long n = count(tok[0], 1000000, "face corner count");
    if (static_cast<long long>(tok.size()) < n + 1)
      bad("the face lists " + std::to_string(tok.size() - 1) + " of its " + std::to_string(n) + " corners");
    for (size_t k = static_cast<size_t>(n) + 1; k < tok.size(); ++k) number(tok[k]);  // its colour
    std::vector<int> idx(static_cast<size_t>(n));
    for (long long k = 0; k < n; ++k)
      idx[static_cast<size_t>(k)] = static_cast<int>(count(tok[static_cast<size_t>(k) + 1], nv - 1, "vertex index"));
    for (size_t c = 2; c < idx.size(); ++c) tris.emplace_back(idx[0], idx[c - 1], idx[c]);
  }
  if (next()) bad("data after the last face the counts announce (" + std::to_string(nv) + " vertices, " +
                  std::to_string(nf) + " faces): a line is duplicated or the counts are wrong");
}

// ---- assimp -------------------------------------------------------------------------------------

struct Collected {
  std::vector<Eigen::Vector3d> pts, nrm;
  std::vector<Eigen::Vector3i> tris;
};

/// Walks the node tree so that meshes placed by a node transform (OBJ groups, STL solids) land where
/// the file puts them.
void collect_node(const aiScene* scene, const aiNode* node, const aiMatrix4x4& parent, Collected& out) {
  const aiMatrix4x4 xf = parent * node->mTransformation;
  aiMatrix3x3 nxf(xf);
  nxf.Inverse().Transpose();
  for (unsigned k = 0; k < node->mNumMeshes; ++k) {
    const aiMesh* m = scene->mMeshes[node->mMeshes[k]];
    const auto base = static_cast<int>(out.pts.size());
    for (unsigned i = 0; i < m->mNumVertices; ++i) {
      const aiVector3D p = xf * m->mVertices[i];
      out.pts.emplace_back(p.x, p.y, p.z);
      if (m->HasNormals()) {
        const aiVector3D n = nxf * m->mNormals[i];
        out.nrm.emplace_back(n.x, n.y, n.z);
      }
    }
    for (unsigned f = 0; f < m->mNumFaces; ++f) {
      const aiFace& face = m->mFaces[f];
      // A polygon as a fan from its first corner (a scanner's quads are convex; what a concave one
      // folds, cleaning repairs and counts). Point and line primitives carry no surface; their vertices
      // stay as points.
      for (unsigned c = 2; c < face.mNumIndices; ++c)
        out.tris.emplace_back(base + static_cast<int>(face.mIndices[0]), base + static_cast<int>(face.mIndices[c - 1]),
                              base + static_cast<int>(face.mIndices[c]));
    }
  }
  for (unsigned c = 0; c < node->mNumChildren; ++c) collect_node(scene, node->mChildren[c], xf, out);
}

void read_with_assimp(const fs::path& file, const std::string& format, Collected& out) {
  Assimp::Importer importer;
  // No post-processing: polygons are fanned in collect_node, and merging and degeneracy removal are the
  // cleaning stage's job, where they are counted. (The library's own triangulation asserts, and so
  // aborts the process, on a polygon with a repeated corner, as a damaged OFF file has.)
  const aiScene* scene = importer.ReadFile(file.string(), 0u);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    throw InputError(file.string(), "cannot read as " + format + ": " + importer.GetErrorString(),
                     "check the file is a valid " + format + " (re-export the scan)");
  }
  collect_node(scene, scene->mRootNode, aiMatrix4x4(), out);
  // Per-vertex normals of a mesh are re-derived later; only a point cloud's normals are worth keeping.
  if (!out.tris.empty() || out.nrm.size() != out.pts.size()) out.nrm.clear();
}

// ---- checks -------------------------------------------------------------------------------------

void check_geometry(const fs::path& file, const std::vector<Eigen::Vector3d>& pts,
                    const std::vector<Eigen::Vector3i>& tris) {
  for (std::size_t i = 0; i < pts.size(); ++i) {
    if (!pts[i].allFinite()) {
      throw InputError(file.string(), "vertex " + std::to_string(i) + " has a NaN or infinite coordinate",
                       "repair or re-export the scan");
    }
  }
  for (const auto& t : tris) {
    for (int k = 0; k < 3; ++k) {
      if (t[k] < 0 || t[k] >= static_cast<int>(pts.size())) {
        throw InputError(file.string(), "a face refers to vertex " + std::to_string(t[k]) + " of " + std::to_string(pts.size()),
                         "repair or re-export the scan");
      }
    }
  }
  // Distinct positions: an STL repeats each vertex once per face, so raw counts say little.
  std::vector<std::array<double, 3>> uniq(pts.size());
  for (std::size_t i = 0; i < pts.size(); ++i) uniq[i] = {pts[i].x(), pts[i].y(), pts[i].z()};
  std::sort(uniq.begin(), uniq.end());
  const auto distinct = static_cast<std::size_t>(std::unique(uniq.begin(), uniq.end()) - uniq.begin());
  if (distinct < 4) {
    throw InputError(file.string(), "only " + std::to_string(distinct) + " distinct points (at least 4 span a volume)",
                     "check that the file holds the whole scan");
  }
  // PCA: singular values of the centred point matrix are proportional to the spreads along the
  // principal axes; a flat patch has a vanishing third one.
  Eigen::MatrixX3d X(static_cast<Eigen::Index>(pts.size()), 3);
  for (std::size_t i = 0; i < pts.size(); ++i) X.row(static_cast<Eigen::Index>(i)) = pts[i].transpose();
  const Eigen::RowVector3d mean = X.colwise().mean();
  X.rowwise() -= mean;
  const Eigen::Matrix3d C = X.transpose() * X;  // 3x3 scatter: cheap even for millions of points
  // Eigenvalues of X^T X are the squared singular values of X (ascending from Eigen's solver).
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C, Eigen::EigenvaluesOnly);
  const Eigen::Vector3d ev = eig.eigenvalues().cwiseMax(0.0);
  const Eigen::Vector3d s(std::sqrt(ev(2)), std::sqrt(ev(1)), std::sqrt(ev(0)));  // descending
  if (!(s(0) > 0.0) || s(2) < kFlatRatio * s(0)) {
    throw InputError(file.string(),
                     "all points lie on a plane (flat patch: thickness/span " +
                         support::format_number("%.3g", s(0) > 0 ? s(2) / s(0) : 0.0) + ")",
                     "scan the whole organ, not one side of it");
  }
}

/// A corm outside 5-500 mm in its largest extent suggests a unit mistake.
void check_units(const fs::path& file, double raw_extent, LengthUnit unit, bool unit_given, std::string* warning) {
  const double mm = raw_extent * metres_per(unit) * 1000.0;
  if (mm >= kMinExtentMm && mm <= kMaxExtentMm) return;
  std::string likely;
  std::string flag;
  for (const auto& [u, name] : {std::pair{LengthUnit::m, "m"}, std::pair{LengthUnit::cm, "cm"}, std::pair{LengthUnit::mm, "mm"}}) {
    const double as = raw_extent * metres_per(u) * 1000.0;
    if (u != unit && as >= kMinExtentMm && as <= kMaxExtentMm) {
      likely = u == LengthUnit::m ? "metres" : u == LengthUnit::cm ? "centimetres" : "millimetres";
      flag = name;
      break;
    }
  }
  const std::string problem =
      "largest extent " + support::format_number("%.4g", mm) + " mm" +
      (likely.empty() ? std::string(": no unit makes it 5-500 mm") : ": looks like " + likely);
  const std::string fix = flag.empty() ? "check the scan's scale" : "pass --units " + flag;
  if (!unit_given) throw InputError(file.string(), problem, fix);
  if (warning != nullptr) *warning = file.string() + ": " + problem + " (outside 5-500 mm); " + fix + " if that is wrong";
}

// ---- writers ------------------------------------------------------------------------------------

template <class T>
void put(std::ostream& os, T v) {
  static_assert(std::is_trivially_copyable_v<T>);
  if constexpr (std::endian::native == std::endian::big && sizeof(T) > 1) {
    auto bytes = std::bit_cast<std::array<char, sizeof(T)>>(v);
    std::reverse(bytes.begin(), bytes.end());
    os.write(bytes.data(), sizeof(T));
  } else {
    os.write(reinterpret_cast<const char*>(&v), sizeof(T));
  }
}

void write_stl_binary(const fs::path& tmp, const fs::path& target, const TriMesh& mesh, double scale) {
  std::ofstream os(tmp, std::ios::binary);
  std::array<char, 80> header{};
  const std::string title = "plantdem binary STL, millimetres";
  std::memcpy(header.data(), title.data(), std::min(title.size(), header.size()));
  os.write(header.data(), header.size());
  put(os, static_cast<std::uint32_t>(mesh.F.rows()));
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    const Eigen::Vector3d a = mesh.V.row(mesh.F(f, 0)).transpose() * scale;
    const Eigen::Vector3d b = mesh.V.row(mesh.F(f, 1)).transpose() * scale;
    const Eigen::Vector3d c = mesh.V.row(mesh.F(f, 2)).transpose() * scale;
    Eigen::Vector3d n = (b - a).cross(c - a);
    if (n.norm() > 0) n.normalize();
    for (const Eigen::Vector3d& p : {n, a, b, c})
      for (int k = 0; k < 3; ++k) put(os, static_cast<float>(p[k]));
    put(os, std::uint16_t{0});
  }
  os.close();
  if (!os) throw InputError(target.string(), "write failed", "check free disk space and permissions");
}

void write_ply_binary(const fs::path& tmp, const fs::path& target, const TriMesh& mesh, double scale) {
  std::ofstream os(tmp, std::ios::binary);
  os << "ply\nformat binary_little_endian 1.0\ncomment plantdem, millimetres\n"
     << "element vertex " << mesh.V.rows() << "\nproperty float x\nproperty float y\nproperty float z\n"
     << "element face " << mesh.F.rows() << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (Eigen::Index v = 0; v < mesh.V.rows(); ++v)
    for (int k = 0; k < 3; ++k) put(os, static_cast<float>(mesh.V(v, k) * scale));
  for (Eigen::Index f = 0; f < mesh.F.rows(); ++f) {
    put(os, std::uint8_t{3});
    for (int k = 0; k < 3; ++k) put(os, static_cast<std::int32_t>(mesh.F(f, k)));
  }
  os.close();
  if (!os) throw InputError(target.string(), "write failed", "check free disk space and permissions");
}

}  // namespace

double metres_per(LengthUnit u) {
  switch (u) {
    case LengthUnit::mm: return 1e-3;
    case LengthUnit::cm: return 1e-2;
    case LengthUnit::m: return 1.0;
  }
  return 1e-3;
}

LengthUnit parse_length_unit(const std::string& text, const std::string& option) {
  const std::string t = lower(text);
  if (t == "mm") return LengthUnit::mm;
  if (t == "cm") return LengthUnit::cm;
  if (t == "m") return LengthUnit::m;
  throw InputError(option, "unknown length unit '" + text + "'", "use mm, cm or m");
}

ImportedScan import_scan(const fs::path& file, LengthUnit unit, bool unit_given, std::string* warning) {
  std::error_code ec;
  if (!fs::exists(file, ec)) throw InputError(file.string(), "file does not exist", "check the path");
  if (!fs::is_regular_file(file, ec)) throw InputError(file.string(), "not a regular file", "give the scan file itself");
  const std::uintmax_t size = fs::file_size(file, ec);
  if (ec) throw InputError(file.string(), "cannot read the file size", "check the file's permissions");
  if (size == 0) throw InputError(file.string(), "file is empty (0 bytes)", "re-export the scan");

  std::string ext = lower(file.extension().string());
  if (!ext.empty() && ext[0] == '.') ext.erase(0, 1);
  if (ext != "stl" && ext != "obj" && ext != "ply" && ext != "off" && ext != "xyz") {
    throw InputError(file.string(), "unknown scan format '" + (ext.empty() ? std::string("(no extension)") : "." + ext) + "'",
                     "give a .stl, .obj, .ply, .off or .xyz file");
  }
  {
    std::ifstream probe(file, std::ios::binary);
    if (!probe) throw InputError(file.string(), "cannot open the file", "check the file's permissions");
  }

  Collected c;
  if (ext == "xyz") {
    read_xyz(file, c.pts, c.nrm);
  } else if (ext == "off") {
    read_off(file, c.pts, c.tris);
  } else {
    if (ext == "stl") check_stl(file, size);
    if (ext == "ply") check_ply(file, size);
    read_with_assimp(file, ext, c);
  }
  if (c.pts.empty()) throw InputError(file.string(), "no vertices in the file", "re-export the scan");

  ImportedScan out;
  out.format = ext;
  out.raw_vertex_count = c.pts.size();
  out.raw_face_count = c.tris.size();
  check_geometry(file, c.pts, c.tris);

  Eigen::Vector3d lo = c.pts[0], hi = c.pts[0];
  for (const auto& p : c.pts) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  check_units(file, (hi - lo).maxCoeff(), unit, unit_given, warning);

  const double s = metres_per(unit);
  out.mesh.V.resize(static_cast<Eigen::Index>(c.pts.size()), 3);
  for (std::size_t i = 0; i < c.pts.size(); ++i) out.mesh.V.row(static_cast<Eigen::Index>(i)) = s * c.pts[i].transpose();
  out.mesh.F.resize(static_cast<Eigen::Index>(c.tris.size()), 3);
  for (std::size_t i = 0; i < c.tris.size(); ++i) out.mesh.F.row(static_cast<Eigen::Index>(i)) = c.tris[i].transpose();
  if (!c.nrm.empty() && c.nrm.size() == c.pts.size()) {
    out.normals.resize(static_cast<Eigen::Index>(c.nrm.size()), 3);
    for (std::size_t i = 0; i < c.nrm.size(); ++i) {
      Eigen::Vector3d n = c.nrm[i];
      if (n.allFinite() && n.norm() > 0) n.normalize();
      out.normals.row(static_cast<Eigen::Index>(i)) = n.transpose();
    }
  }
  return out;
}

void write_mesh(const fs::path& file, const TriMesh& mesh, double file_units_per_metre) {
  const std::string ext = lower(file.extension().string());
  if (ext != ".stl" && ext != ".ply") {
    throw InputError(file.string(), "cannot write mesh format '" + (ext.empty() ? std::string("(no extension)") : ext) + "'",
                     "name the output .stl or .ply");
  }
  if (mesh.F.rows() == 0) throw InputError(file.string(), "the mesh has no faces to write", "write a surface, not a point cloud");
  if (!(file_units_per_metre > 0) || !std::isfinite(file_units_per_metre)) {
    throw InputError(
        file.string(),
        "file units per metre must be positive, got " + support::format_number("%.4g", file_units_per_metre),
        "");
  }
  if (!mesh.V.allFinite()) throw InputError(file.string(), "the mesh has a NaN or infinite coordinate", "clean the mesh first");
  if (mesh.F.size() > 0 && (mesh.F.minCoeff() < 0 || mesh.F.maxCoeff() >= mesh.V.rows())) {
    throw InputError(file.string(), "a face refers to a vertex that does not exist", "");
  }
  write_atomically(file, [&](const fs::path& tmp) {
    if (ext == ".stl")
      write_stl_binary(tmp, file, mesh, file_units_per_metre);
    else
      write_ply_binary(tmp, file, mesh, file_units_per_metre);
  });
}

}  // namespace plantdem::builder
