// run.h5 and run.xdmf of `plantdem run`; see run_output.hpp for the crash-safety rationale and
// docs/scenario-format.md for the layout.
#include "solver/io/run_output.hpp"

#include <H5Cpp.h>

#include <algorithm>
#include <cstdio>
#include <mutex>
#include <sstream>
#include <system_error>

#include "solver/atomic_file.hpp"
#include "solver/io/h5_attributes.hpp"
#include "solver/error.hpp"

namespace plantdem::io {

namespace fs = std::filesystem;

namespace {

static_assert(sizeof(dem::Vec3) == 3 * sizeof(double), "positions are written as N x 3 doubles in place");

using h5::make_group;
using h5::put;
void put(H5::H5Object& obj, const std::string& key, long value) {
  const long long v = value;
  H5::Attribute a = obj.createAttribute(key, H5::PredType::NATIVE_LLONG, H5::DataSpace(H5S_SCALAR));
  a.write(H5::PredType::NATIVE_LLONG, &v);
}

std::string get_str(const H5::H5Object& obj, const std::string& key) {
  H5::Attribute a = obj.openAttribute(key);
  std::string v;
  a.read(a.getStrType(), v);
  return v;
}
double get_num(const H5::H5Object& obj, const std::string& key) {
  double v = 0.0;
  obj.openAttribute(key).read(H5::PredType::NATIVE_DOUBLE, &v);
  return v;
}

/// A fixed-size array dataset: rows x cols (cols 1: a column).
template <class T>
void put_array(H5::Group& g, const std::string& name, const H5::PredType& type, const T* data, hsize_t rows,
               hsize_t cols, const std::string& units) {
  const hsize_t dims[2] = {rows, cols};
  H5::DataSet d = g.createDataSet(name, type, H5::DataSpace(cols > 1 ? 2 : 1, dims));
  if (rows * cols > 0) d.write(data, type);
  if (!units.empty()) put(d, "units", units);
}

/// Extendable 1-D series (chunked, unlimited) for the sensor channels.
H5::DataSet make_series(H5::Group& g, const std::string& name, const H5::PredType& type, const std::string& units) {
  const hsize_t zero = 0, unlimited = H5S_UNLIMITED, chunk = 1024;
  H5::DSetCreatPropList plist;
  plist.setChunk(1, &chunk);
  H5::DataSet d = g.createDataSet(name, type, H5::DataSpace(1, &zero, &unlimited), plist);
  put(d, "units", units);
  return d;
}

hsize_t extent(const H5::DataSet& d) {
  hsize_t n = 0;
  d.getSpace().getSimpleExtentDims(&n);
  return n;
}

/// HDF5 names cannot hold '/': a geometry named "a/b" becomes the dataset "a_b".
std::string dataset_name(std::string s) {
  for (char& c : s)
    if (c == '/') c = '_';
  return s == "." ? "_" : s;
}

const double* coords(const std::vector<dem::Vec3>& v) { return v.empty() ? nullptr : v.front().data(); }

std::string snapshot_name(long k) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%06ld", k);
  return buf;
}

// The serial HDF5 library is not thread-safe: one lock for every call into it from this file.
std::recursive_mutex& hdf5_mutex() {
  static std::recursive_mutex m;
  return m;
}
using Lock = std::lock_guard<std::recursive_mutex>;

std::vector<std::string> children(const H5::Group& g) {
  std::vector<std::string> out;
  const hsize_t n = g.getNumObjs();
  for (hsize_t k = 0; k < n; ++k) out.push_back(g.getObjnameByIdx(k));
  return out;
}

}  // namespace

std::string channel_unit(const std::string& c) {
  auto ends = [&](const std::string& s) { return c.size() > s.size() && c.compare(c.size() - s.size(), s.size(), s) == 0; };
  if (ends("_Nm")) return "N m";
  if (ends("_J")) return "J";
  if (ends("_N")) return "N";
  if (ends("_m")) return "m";
  if (ends("_s")) return "s";
  return "1";  // counts (contacts, bonds) and ratios (eta)
}

struct RunOutput::Impl {
  fs::path dir, tmp, final_file;
  H5::H5File file;
  std::vector<std::string> channels;
  std::vector<H5::DataSet> series;  // time_s, step, then one per channel
  std::vector<double> buf_time;
  std::vector<long long> buf_step;
  std::vector<std::vector<double>> buf_values;  // per channel
  hsize_t rows_written = 0;
  long snapshots = 0;
  bool closed = false;
  std::string label_name;  // set_particle_label
  std::vector<int> label_values;
  std::vector<std::string> label_names;

  void write_rows() {
    const hsize_t add = buf_time.size();
    if (add == 0) return;
    const hsize_t total = rows_written + add;
    auto write = [&](H5::DataSet& d, const void* data, const H5::PredType& type) {
      d.extend(&total);
      H5::DataSpace file_space = d.getSpace();
      file_space.selectHyperslab(H5S_SELECT_SET, &add, &rows_written);
      H5::DataSpace mem(1, &add);
      d.write(data, type, mem, file_space);
    };
    write(series[0], buf_time.data(), H5::PredType::NATIVE_DOUBLE);
    write(series[1], buf_step.data(), H5::PredType::NATIVE_LLONG);
    for (size_t c = 0; c < channels.size(); ++c) write(series[2 + c], buf_values[c].data(), H5::PredType::NATIVE_DOUBLE);
    rows_written = total;
    buf_time.clear();
    buf_step.clear();
    for (auto& b : buf_values) b.clear();
  }
};

RunOutput::RunOutput(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RunOutput::RunOutput(RunOutput&&) noexcept = default;
RunOutput& RunOutput::operator=(RunOutput&& o) noexcept {
  Lock lock(hdf5_mutex());
  impl_ = std::move(o.impl_);
  return *this;
}
RunOutput::~RunOutput() {
  Lock lock(hdf5_mutex());
  impl_.reset();
}

void RunOutput::set_particle_label(const std::string& name, std::vector<int> values, std::vector<std::string> names) {
  Impl& im = *impl_;
  im.label_name = dataset_name(name);
  im.label_values = std::move(values);
  im.label_names = std::move(names);
}

RunOutput RunOutput::create(const fs::path& run_dir, const std::vector<std::string>& channels,
                            const std::string& scenario, double time_step) {
  Lock lock(hdf5_mutex());
  auto im = std::make_unique<Impl>();
  im->dir = run_dir;
  im->tmp = run_dir / "run.h5.tmp";
  im->final_file = run_dir / "run.h5";
  im->channels = channels;
  im->buf_values.resize(channels.size());
  try {
    H5::Exception::dontPrint();
    fs::create_directories(run_dir);
    im->file = H5::H5File(im->tmp.string(), H5F_ACC_TRUNC);
    H5::Group root = im->file.openGroup("/");
    put(root, "format", std::string(kRunFormatName));
    put(root, "schema_version", kRunSchemaVersion);
    put(root, "scenario", scenario);
    put(root, "time_step_s", time_step);
    H5::Group sensors = make_group(root, "sensors");
    im->series.push_back(make_series(sensors, "time_s", H5::PredType::NATIVE_DOUBLE, "s"));
    im->series.push_back(make_series(sensors, "step", H5::PredType::NATIVE_LLONG, "1"));
    for (const auto& c : channels) {
      H5::DataSet d = make_series(sensors, dataset_name(c), H5::PredType::NATIVE_DOUBLE, channel_unit(c));
      put(d, "column", c);
      im->series.push_back(d);
    }
    make_group(root, "snapshots");
    im->file.flush(H5F_SCOPE_GLOBAL);
  } catch (const H5::Exception& e) {
    throw InputError(im->tmp.string(), "cannot be written: " + e.getDetailMsg(), "check the -o folder");
  }
  return RunOutput(std::move(im));
}

RunOutput RunOutput::resume(const fs::path& run_dir, const std::vector<std::string>& channels, long rows,
                            long snapshots) {
  Lock lock(hdf5_mutex());
  auto im = std::make_unique<Impl>();
  im->dir = run_dir;
  im->tmp = run_dir / "run.h5.tmp";
  im->final_file = run_dir / "run.h5";
  im->channels = channels;
  im->buf_values.resize(channels.size());
  const std::string fix = "rerun without --resume";
  if (!fs::exists(im->tmp)) {
    if (!fs::exists(im->final_file))
      throw InputError(im->tmp.string(), "is missing (nor is there a run.h5): the run's output cannot be continued", fix);
    fs::copy_file(im->final_file, im->tmp, fs::copy_options::overwrite_existing);
  }
  const std::string where = im->tmp.string();
  try {
    H5::Exception::dontPrint();
    im->file = H5::H5File(where, H5F_ACC_RDWR);
    H5::Group root = im->file.openGroup("/");
    if (!root.attrExists("format") || get_str(root, "format") != kRunFormatName)
      throw InputError(where, "field '/format' is not '" + std::string(kRunFormatName) + "'", fix);
    H5::Group sensors = root.openGroup("sensors");
    std::vector<std::string> names = {"time_s", "step"};
    for (const auto& c : channels) names.push_back(dataset_name(c));
    for (const auto& n : names) {
      if (!sensors.nameExists(n))
        throw InputError(where, "has no sensor channel '/sensors/" + n + "': it was written by another scenario", fix);
      H5::DataSet d = sensors.openDataSet(n);
      const hsize_t have = extent(d);
      if (have < static_cast<hsize_t>(rows))
        throw InputError(where, "holds " + std::to_string(have) + " rows of '/sensors/" + n + "', the checkpoint " +
                         std::to_string(rows), fix);
      const hsize_t keep = static_cast<hsize_t>(rows);
      d.extend(&keep);
      im->series.push_back(d);
    }
    im->rows_written = static_cast<hsize_t>(rows);
    H5::Group snaps = root.openGroup("snapshots");
    const std::vector<std::string> have = children(snaps);
    long present = 0;
    for (const auto& n : have) {
      const long k = std::stol(n);
      if (k < snapshots) {
        ++present;
      } else if (H5Ldelete(snaps.getId(), n.c_str(), H5P_DEFAULT) < 0) {
        throw InputError(where, "cannot remove snapshot '/snapshots/" + n + "'", fix);
      }
    }
    if (present != snapshots)
      throw InputError(where, "holds " + std::to_string(present) + " snapshots before the checkpoint, which expects " +
                       std::to_string(snapshots), fix);
    im->snapshots = snapshots;
    im->file.flush(H5F_SCOPE_GLOBAL);
  } catch (const H5::Exception& e) {
    throw InputError(where, "unreadable run file: " + e.getDetailMsg(), fix);
  } catch (const std::invalid_argument&) {
    throw InputError(where, "has a snapshot group that is not numbered", fix);
  }
  return RunOutput(std::move(im));
}

void RunOutput::append_row(double time, long step, const std::vector<double>& values) {
  Impl& im = *impl_;
  im.buf_time.push_back(time);
  im.buf_step.push_back(step);
  for (size_t c = 0; c < im.channels.size(); ++c) im.buf_values[c].push_back(values.at(c));
}

void RunOutput::set_scenario(const std::string& scenario) {
  Lock lock(hdf5_mutex());
  try {
    H5::Group root = impl_->file.openGroup("/");
    if (root.attrExists("scenario")) root.removeAttr("scenario");
    put(root, "scenario", scenario);
  } catch (const H5::Exception& e) {
    throw StageError("run output", impl_->tmp.string() + ": writing failed: " + e.getDetailMsg());
  }
}

void RunOutput::flush() {
  Lock lock(hdf5_mutex());
  try {
    impl_->write_rows();
    impl_->file.flush(H5F_SCOPE_GLOBAL);
  } catch (const H5::Exception& e) {
    throw StageError("run output", impl_->tmp.string() + ": writing failed: " + e.getDetailMsg());
  }
}

void RunOutput::snapshot(const dem::World& w) {
  Lock lock(hdf5_mutex());
  Impl& im = *impl_;
  const dem::Particles& p = w.particles();
  const hsize_t n = static_cast<hsize_t>(p.size());
  try {
    H5::Group root = im.file.openGroup("/");
    if (!root.nameExists("geometry_names")) {
      std::vector<const char*> names;
      for (const auto& g : w.geometries()) names.push_back(g.def.name.c_str());
      const hsize_t ng = names.size();
      H5::StrType t(H5::PredType::C_S1, H5T_VARIABLE);
      H5::DataSet d = root.createDataSet("geometry_names", t, H5::DataSpace(1, &ng));
      if (ng > 0) d.write(names.data(), t);
    }
    H5::Group snaps = root.openGroup("snapshots");
    H5::Group g = snaps.createGroup(snapshot_name(im.snapshots));
    put(g, "time_s", w.time());
    put(g, "step", w.step_count());
    const auto& D = H5::PredType::NATIVE_DOUBLE;
    const auto& I = H5::PredType::NATIVE_INT;
    put_array(g, "position_m", D, coords(p.x), n, 3, "m");
    put_array(g, "velocity_m_s", D, coords(p.v), n, 3, "m/s");
    put_array(g, "angular_velocity_rad_s", D, coords(p.w), n, 3, "rad/s");
    put_array(g, "radius_m", D, p.r.data(), n, 1, "m");
    put_array(g, "material", I, p.material.data(), n, 1, "");
    put_array(g, "body", I, p.body.data(), n, 1, "");
    if (!im.label_name.empty()) {
      if (im.label_values.size() != n)
        throw StageError("run output", im.tmp.string() + ": the particle label '" + im.label_name + "' has " +
                         std::to_string(im.label_values.size()) + " values for " + std::to_string(n) + " particles");
      put_array(g, im.label_name, I, im.label_values.data(), n, 1, "");
      const std::string names = im.label_name + "_names";
      if (!root.nameExists(names)) {
        std::vector<const char*> v;
        for (const auto& s : im.label_names) v.push_back(s.c_str());
        const hsize_t nn = v.size();
        H5::StrType t(H5::PredType::C_S1, H5T_VARIABLE);
        H5::DataSet d = root.createDataSet(names, t, H5::DataSpace(1, &nn));
        if (nn > 0) d.write(v.data(), t);
      }
    }
    const auto& bi = w.bond_i();
    const auto& bj = w.bond_j();
    const auto& broken = w.bond_broken();
    const hsize_t nb = bi.size();
    std::vector<int> pair(2 * nb), intact(nb);
    for (hsize_t b = 0; b < nb; ++b) {
      pair[2 * b] = bi[b];
      pair[2 * b + 1] = bj[b];
      intact[b] = broken[b] ? 0 : 1;
    }
    put_array(g, "bond_pair", I, pair.data(), nb, 2, "");
    put_array(g, "bond_intact", I, intact.data(), nb, 1, "");
    const auto& geoms = w.geometries();
    const hsize_t ng = geoms.size();
    std::vector<double> gx(3 * ng), gf(3 * ng);
    for (hsize_t k = 0; k < ng; ++k)
      for (int a = 0; a < 3; ++a) {
        gx[3 * k + a] = geoms[k].position[a];
        gf[3 * k + a] = geoms[k].force[a];
      }
    put_array(g, "geometry_position_m", D, gx.data(), ng, 3, "m");
    put_array(g, "geometry_force_N", D, gf.data(), ng, 3, "N");
    ++im.snapshots;
  } catch (const H5::Exception& e) {
    throw StageError("run output", im.tmp.string() + ": writing a snapshot failed: " + e.getDetailMsg());
  }
  flush();
}

long RunOutput::rows() const { return static_cast<long>(impl_->rows_written + impl_->buf_time.size()); }
long RunOutput::snapshots() const { return impl_->snapshots; }

void RunOutput::finish() {
  Lock lock(hdf5_mutex());
  Impl& im = *impl_;
  flush();
  im.series.clear();
  im.file.close();
  std::error_code ec;
  fs::rename(im.tmp, im.final_file, ec);
  if (ec) throw StageError("run output", "cannot rename " + im.tmp.string() + " to run.h5: " + ec.message());
  write_run_xdmf(im.dir / "run.xdmf", im.final_file);
}

void write_run_xdmf(const fs::path& xdmf_file, const fs::path& h5_file) {
  Lock lock(hdf5_mutex());
  const std::string h5 = h5_file.filename().string();
  struct Snap {
    std::string name;
    double time;
    hsize_t n, nb, ng;
    std::vector<std::string> labels;  // integer per-particle datasets beyond the fixed layout
  };
  std::vector<Snap> snaps;
  try {
    H5::H5File f(h5_file.string(), H5F_ACC_RDONLY);
    H5::Group s = f.openGroup("/snapshots");
    for (const auto& name : children(s)) {
      H5::Group g = s.openGroup(name);
      auto rows = [&](const char* d) { return extent(g.openDataSet(d)); };
      snaps.push_back({name, get_num(g, "time_s"), rows("position_m"), rows("bond_intact"), rows("geometry_position_m"), {}});
      static const char* fixed[] = {"position_m", "velocity_m_s", "angular_velocity_rad_s", "radius_m", "material",
                                    "body", "bond_pair", "bond_intact", "geometry_position_m", "geometry_force_N"};
      for (const auto& c : children(g)) {
        if (std::find(std::begin(fixed), std::end(fixed), c) != std::end(fixed)) continue;
        if (g.childObjType(c) != H5O_TYPE_DATASET) continue;
        H5::DataSet d = g.openDataSet(c);
        if (d.getTypeClass() == H5T_INTEGER && d.getSpace().getSimpleExtentNdims() == 1 &&
            extent(d) == snaps.back().n)
          snaps.back().labels.push_back(c);
      }
    }
  } catch (const H5::Exception& e) {
    throw StageError("run output", h5_file.string() + ": cannot be read for the XDMF sidecar: " + e.getDetailMsg());
  }
  auto item = [&](const std::string& path, const std::string& dims, const std::string& type, int precision) {
    std::ostringstream o;
    o << "<DataItem Dimensions=\"" << dims << "\" NumberType=\"" << type << "\" Precision=\"" << precision
      << "\" Format=\"HDF\">" << h5 << ":" << path << "</DataItem>";
    return o.str();
  };
  auto attr = [&](const std::string& name, const std::string& kind, const std::string& path, const std::string& dims,
                  const std::string& type, int precision, const std::string& center) {
    return "          <Attribute Name=\"" + name + "\" AttributeType=\"" + kind + "\" Center=\"" + center +
           "\">\n            " + item(path, dims, type, precision) + "\n          </Attribute>\n";
  };
  std::ostringstream x;
  x.precision(17);
  x << "<?xml version=\"1.0\" ?>\n<!DOCTYPE Xdmf SYSTEM \"Xdmf.dtd\" []>\n"
    << "<!-- plantdem run: one time step per snapshot; particles as points (use a Glyph filter scaled by\n"
    << "     radius_m), bonds as two-point lines, geometries as their reference points. Arrays live in " << h5
    << "\n     (docs/scenario-format.md). -->\n"
    << "<Xdmf Version=\"3.0\">\n  <Domain>\n    <Grid Name=\"run\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
  for (const Snap& s : snaps) {
    const std::string base = "/snapshots/" + s.name + "/";
    const std::string n = std::to_string(s.n);
    const std::string geometry = "          <Geometry GeometryType=\"XYZ\">\n            " +
                                 item(base + "position_m", n + " 3", "Float", 8) + "\n          </Geometry>\n";
    x << "      <Grid Name=\"snapshot_" << s.name << "\" GridType=\"Collection\" CollectionType=\"Spatial\">\n"
      << "        <Time Value=\"" << s.time << "\"/>\n";
    x << "        <Grid Name=\"particles\" GridType=\"Uniform\">\n"
      << "          <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << n << "\" NodesPerElement=\"1\"/>\n"
      << geometry << attr("velocity_m_s", "Vector", base + "velocity_m_s", n + " 3", "Float", 8, "Node")
      << attr("angular_velocity_rad_s", "Vector", base + "angular_velocity_rad_s", n + " 3", "Float", 8, "Node")
      << attr("radius_m", "Scalar", base + "radius_m", n, "Float", 8, "Node")
      << attr("material", "Scalar", base + "material", n, "Int", 4, "Node")
      << attr("body", "Scalar", base + "body", n, "Int", 4, "Node");
    for (const auto& l : s.labels) x << attr(l, "Scalar", base + l, n, "Int", 4, "Node");
    x << "        </Grid>\n";
    if (s.nb > 0 && s.n > 0) {
      const std::string nb = std::to_string(s.nb);
      x << "        <Grid Name=\"bonds\" GridType=\"Uniform\">\n"
        << "          <Topology TopologyType=\"Polyline\" NumberOfElements=\"" << nb << "\" NodesPerElement=\"2\">\n"
        << "            " << item(base + "bond_pair", nb + " 2", "Int", 4) << "\n          </Topology>\n"
        << geometry << attr("intact", "Scalar", base + "bond_intact", nb, "Int", 4, "Cell") << "        </Grid>\n";
    }
    if (s.ng > 0) {
      const std::string ng = std::to_string(s.ng);
      x << "        <Grid Name=\"geometries\" GridType=\"Uniform\">\n"
        << "          <Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" << ng << "\" NodesPerElement=\"1\"/>\n"
        << "          <Geometry GeometryType=\"XYZ\">\n            "
        << item(base + "geometry_position_m", ng + " 3", "Float", 8) << "\n          </Geometry>\n"
        << attr("force_N", "Vector", base + "geometry_force_N", ng + " 3", "Float", 8, "Node") << "        </Grid>\n";
    }
    x << "      </Grid>\n";
  }
  x << "    </Grid>\n  </Domain>\n</Xdmf>\n";
  write_text_atomically(xdmf_file, x.str());
}

}  // namespace plantdem::io
