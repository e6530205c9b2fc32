// Checkpoint and restart of a World: save_state() / load_state() (declared in world.hpp).
//
// Format (binary, native little-endian, versioned by World::kStateVersion):
//   16 bytes magic "plantdem-state\0\0", u32 version, u32 endianness mark 0x01020304,
//   the set-up fingerprint (counts, geometry names, radii, materials, bodies: refused when they differ
//   from the world being restored), every dynamic member in the order of World::state_fields(),
//   and a 64-bit FNV-1a checksum of everything before it.
// A vector is a u64 length and its elements; a std::optional a u8 flag and its value.
//
// Rationale.
// - One list of members (state_fields) serves both directions, and one overload of put() per type
//   says how that type is written, so adding a member to World is one line here and cannot be saved
//   and restored differently.
// - Everything the next step reads is captured, down to the caches (pair slots, wall forces, bond
//   forces, the per-particle bond index): a restored world then takes exactly the same branches and
//   sums exactly the same numbers as the world that was saved, so it continues bit-identically
//   (tests/validation/test_checkpoint.cpp). Static set-up (materials, the interaction table,
//   settings, geometry shapes and kinematics) comes from the scenario the world is rebuilt from.
// - Doubles are copied as bytes, never printed: printing and re-parsing is exact only with care, and
//   the bytes are the state.
#include <algorithm>
#include <cstring>
#include <istream>
#include <ostream>
#include <string>
#include <type_traits>

#include "solver/world.hpp"
#include "support/binary_io.hpp"

namespace plantdem::dem {

namespace {

constexpr char kMagic[16] = {'p', 'l', 'a', 'n', 't', 'd', 'e', 'm', '-', 's', 't', 'a', 't', 'e', 0, 0};
constexpr std::uint32_t kEndianMark = 0x01020304u;
const char* const kWhere = "checkpoint";

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 is written as three doubles");
static_assert(sizeof(Quat) == 4 * sizeof(double), "Quat is written as four doubles");

const char* const kTruncatedFix =
    "the run that wrote it was interrupted or the file was cut; rerun without --resume";

class StateWriter {
 public:
  explicit StateWriter(std::ostream& out) : out_(out) {}
  void raw(const void* p, size_t n) { out_.bytes(p, n); }
  template <class T>
  void length(const std::vector<T>& v) {
    out_.count(v);
  }
  void checksum() { out_.pod(out_.checksum()); }
  const char* field = "";

 private:
  support::BinaryWriter out_;
};

class StateReader {
 public:
  explicit StateReader(std::istream& in)
      : in_(
            in, kWhere, [this] { return std::string("is truncated (it ends inside '") + field + "')"; },
            kTruncatedFix) {}
  void raw(void* p, size_t n) { in_.bytes(p, n); }
  template <class T>
  void length(std::vector<T>& v) {
    in_.count(v);
  }
  void checksum() {
    const std::uint64_t want = in_.checksum();
    const auto got = in_.pod<std::uint64_t>();
    if (got != want)
      throw InputError(kWhere, "is corrupt: its checksum does not match its contents",
                       "restore an intact checkpoint or rerun without --resume");
  }
  const char* field = "";

 private:
  support::BinaryReader in_;
};

// put(): one overload per type, used for saving (A = StateWriter, T const) and loading
// (A = StateReader, T mutable) alike.

template <class T>
constexpr bool kBytes = std::is_arithmetic_v<std::remove_const_t<T>> || std::is_enum_v<std::remove_const_t<T>> ||
                        std::is_same_v<std::remove_const_t<T>, Vec3> || std::is_same_v<std::remove_const_t<T>, Quat>;

template <class A, class T>
  requires kBytes<T>
void put(A& a, T& v) {
  a.raw(&v, sizeof v);
}

template <class A, class T>
void put(A& a, std::optional<T>& v) {
  unsigned char has = v.has_value();
  a.raw(&has, 1);
  if (has) {
    if (!v) v.emplace();
    put(a, *v);
  }
}
template <class A, class T>
void put(A& a, const std::optional<T>& v) {
  const unsigned char has = v.has_value();
  a.raw(&has, 1);
  if (has) put(a, *v);
}

template <class A, class H>
  requires std::is_same_v<std::remove_const_t<H>, ContactHistory>
void put(A& a, H& h) {
  put(a, h.xi);
  put(a, h.jkr_a);
  put(a, h.rest_overlap);
  put(a, h.active);
}

template <class A, class S>
  requires std::is_same_v<std::remove_const_t<S>, BondSection>
void put(A& a, S& s) {
  put(a, s.radius);
  put(a, s.area);
  put(a, s.polar);
  if constexpr (!std::is_const_v<S>) derive_section(s);  // read: the same bits as bond_section gave
}

template <class A, class P>
  requires std::is_same_v<std::remove_const_t<P>, BondParams>
void put(A& a, P& p) {
  put(a, p.normal_stiffness);
  put(a, p.shear_stiffness);
  put(a, p.critical_normal_stress);
  put(a, p.critical_shear_stress);
  put(a, p.radius);
}

template <class A, class L>
  requires std::is_same_v<std::remove_const_t<L>, BondLoad>
void put(A& a, L& l) {
  put(a, l.fn);
  put(a, l.ft);
  put(a, l.mn);
  put(a, l.mt);
}

/// The moving state of a geometry. Its shape, kinematics and servo settings come from the scenario;
/// the servo has no state of its own besides `force` (its speed is computed from the last force).
template <class A, class G>
  requires std::is_same_v<std::remove_const_t<G>, Geometry>
void put(A& a, G& g) {
  put(a, g.position);
  put(a, g.velocity);
  put(a, g.moved);
  put(a, g.force);
  put(a, g.torque);
}

// Vectors come after the element types: an element overload must be declared before its use here.
template <class A, class T>
  requires kBytes<T>
void put(A& a, std::vector<T>& v) {
  a.length(v);
  a.raw(v.data(), v.size() * sizeof(T));
}
template <class A, class T>
  requires kBytes<T>
void put(A& a, const std::vector<T>& v) {
  a.length(v);
  a.raw(v.data(), v.size() * sizeof(T));
}
template <class A, class T>
  requires(!kBytes<T>)
void put(A& a, std::vector<T>& v) {
  a.length(v);
  for (T& e : v) put(a, e);
}
template <class A, class T>
  requires(!kBytes<T>)
void put(A& a, const std::vector<T>& v) {
  a.length(v);
  for (const T& e : v) put(a, e);
}

/// Elements of a type this file cannot name (World's private records), visited by `each`.
template <class A, class V, class F>
void put_each(A& a, V& v, F&& each) {
  a.length(v);
  for (auto& e : v) each(e);
}

template <class A, class P>
  requires std::is_same_v<std::remove_const_t<P>, PairList>
void put(A& a, P& p) {
  put(a, p.start);
  put(a, p.nbr);
  put(a, p.tstart);
  put(a, p.tpair);
}

template <class A, class P>
  requires std::is_same_v<std::remove_const_t<P>, Particles>
void put(A& a, P& p) {
  put(a, p.x);
  put(a, p.v);
  put(a, p.w);
  put(a, p.f);
  put(a, p.t);
  put(a, p.f_ext);
  put(a, p.r);
  put(a, p.rc);
  put(a, p.m);
  put(a, p.m_contact);
  put(a, p.inv_m);
  put(a, p.inv_i);
  put(a, p.material);
  put(a, p.body);
  put(a, p.motion);
}

template <class A, class B>
  requires std::is_same_v<std::remove_const_t<B>, Bodies>
void put(A& a, B& b) {
  put(a, b.x);
  put(a, b.v);
  put(a, b.l);
  put(a, b.q);
  put(a, b.inertia);
  put(a, b.m);
  put(a, b.f);
  put(a, b.t);
  put(a, b.member_start);
  put(a, b.members);
  put(a, b.member_offset);
}

/// What must agree between the saved world and the one restored into: a checkpoint of another
/// scenario is refused before anything is overwritten.
struct Fingerprint {
  std::vector<int> counts;  // particles, bodies, geometries, materials
  std::vector<std::string> geometry_names;
  std::vector<double> radius;
  std::vector<int> material, body;
};

Fingerprint fingerprint_of(const Particles& p, const Bodies& b, const std::vector<Geometry>& g, int materials) {
  Fingerprint f;
  f.counts = {p.size(), b.size(), static_cast<int>(g.size()), materials};
  for (const Geometry& x : g) f.geometry_names.push_back(x.def.name);
  f.radius = p.r;
  f.material = p.material;
  f.body = p.body;
  return f;
}

template <class A, class F>
void put_fingerprint(A& a, F& f) {
  a.field = "set-up";
  put(a, f.counts);
  a.length(f.geometry_names);
  for (auto& s : f.geometry_names) {
    std::vector<char> c(s.begin(), s.end());
    put(a, c);
    if constexpr (!std::is_const_v<F>) s.assign(c.begin(), c.end());
  }
  put(a, f.radius);
  put(a, f.material);
  put(a, f.body);
}

}  // namespace

template <class Self, class Archive>
void World::state_fields(Self& w, Archive& ar) {
  // The list of dynamic members. A new member of World that changes from step to step (or is a cache
  // the next step reads) is one line here.
  auto field = [&ar](const char* name, auto& member) {
    ar.field = name;
    put(ar, member);
  };
  field("time", w.time_);
  field("steps", w.steps_);
  field("dt", w.dt_);
  field("rayleigh", w.rayleigh_);
  field("skin", w.skin_);
  field("margin", w.margin_);
  field("rebuilds", w.rebuilds_);
  field("gravity", w.gravity_);
  field("particles", w.p_);
  field("bodies", w.b_);
  field("geometries", w.geoms_);
  field("pairs", w.pairs_);
  field("hist", w.hist_);
  field("active", w.active_);
  field("bonded", w.bonded_);
  field("asleep", w.asleep_);
  ar.field = "slot";
  put_each(ar, w.slot_, [&ar](auto& s) {
    put(ar, s.f);
    put(ar, s.tj);
  });
  field("f_row", w.f_row_);
  field("t_row", w.t_row_);
  field("e_row", w.e_row_);
  field("x_build", w.x_build_);
  field("wstart", w.wstart_);
  field("wgeom", w.wgeom_);
  field("whist", w.whist_);
  field("wactive", w.wactive_);
  field("wforce", w.wforce_);
  field("wpoint", w.wpoint_);
  field("wroll", w.wroll_);
  field("e_wall", w.e_wall_);
  field("bond_i", w.bond_i_);
  field("bond_j", w.bond_j_);
  field("bond_sec", w.bond_sec_);
  field("bond_par", w.bond_par_);
  field("bond_load", w.bond_load_);
  field("bond_broken", w.bond_broken_);
  field("bf", w.bf_);
  field("bti", w.bti_);
  field("btj", w.btj_);
  field("e_bond", w.e_bond_);
  field("pbond_start", w.pbond_start_);
  field("pbond", w.pbond_);
  field("partners", w.partners_);
  field("bonds_formed", w.bonds_formed_);
  field("fb", w.fb_);
  field("tb", w.tb_);
  field("bfb", w.bfb_);
  field("btb", w.btb_);
}

void World::save_state(std::ostream& out) const {
  if (!initialized_) throw StageError("checkpoint", "the world is not initialised: nothing to save");
  StateWriter ar(out);
  ar.raw(kMagic, sizeof kMagic);
  const std::uint32_t version = kStateVersion, mark = kEndianMark;
  ar.raw(&version, sizeof version);
  ar.raw(&mark, sizeof mark);
  const Fingerprint fp = fingerprint_of(p_, b_, geoms_, table_.material_count());
  put_fingerprint(ar, fp);
  state_fields(*this, ar);
  ar.checksum();
  if (!out) throw StageError("checkpoint", "writing the world state failed (disk full?)");
}

void World::load_state(std::istream& in) {
  if (!initialized_)
    throw StageError("checkpoint", "restore into a world built from the same set-up and initialised first");
  StateReader ar(in);
  ar.field = "header";
  char magic[sizeof kMagic];
  ar.raw(magic, sizeof magic);
  if (std::memcmp(magic, kMagic, sizeof kMagic) != 0)
    throw InputError(kWhere, "is not a plantdem world state (wrong magic bytes)", "give a checkpoint.bin written by plantdem run");
  std::uint32_t version = 0, mark = 0;
  ar.raw(&version, sizeof version);
  ar.raw(&mark, sizeof mark);
  if (version != kStateVersion)
    throw InputError(kWhere, "has world-state version " + std::to_string(version) + "; this plantdem reads version " +
                     std::to_string(kStateVersion),
                     "resume with the plantdem that wrote it, or rerun without --resume");
  if (mark != kEndianMark)
    throw InputError(kWhere, "was written on a machine of the other byte order", "rerun without --resume");
  Fingerprint saved;
  put_fingerprint(ar, saved);
  const Fingerprint here = fingerprint_of(p_, b_, geoms_, table_.material_count());
  const char* names[4] = {"particles", "clumps", "geometries", "materials"};
  for (size_t k = 0; k < 4 && k < saved.counts.size(); ++k)
    if (saved.counts[k] != here.counts[k])
      throw InputError(kWhere, "was written for another set-up: " + std::to_string(saved.counts[k]) + " " + names[k] +
                       ", this one has " + std::to_string(here.counts[k]),
                       "resume with the scenario that wrote it, or rerun without --resume");
  if (saved.counts.size() != 4 || saved.geometry_names != here.geometry_names || saved.radius != here.radius ||
      saved.material != here.material || saved.body != here.body)
    throw InputError(kWhere, "was written for another set-up (geometry names, radii, materials or clumps differ)",
                     "resume with the scenario that wrote it, or rerun without --resume");
  // Read into a copy so a truncated or corrupt stream leaves this world as it was.
  World next(*this);
  state_fields(next, ar);
  ar.field = "checksum";
  ar.checksum();
  next.split_threads_ = 0;  // the work split follows the loaded pair list
  next.bond_share_.clear();  // derived from the loaded bonds on the next force pass
  next.index_awake();
  next.bad_particle_ = -1;
  *this = std::move(next);
}

}  // namespace plantdem::dem
