// The pull's checkpoint: run_dir/checkpoint.bin, written atomically after a whole step, read on resume.
//
// Rationale.
// - Layout: magic, version, the pull's identity (speed, clamp mode, time step, particle count), the
//   output's row and snapshot counts, the effects' key; then the protocol's own state
//   (protocol_state()), the bond ledger, the world (World::save_state) and the effects' hook state.
//   Raw little-endian values: one machine's checkpoint, as the world's own.
// - A checkpoint of another pull (other speed, mode, step, particle count or effects) is refused naming
//   both, not resumed into a different run. The one exception is a sweep's shared squeeze
//   (PullSpec::from_shared_squeeze): a checkpoint written at the step that starts the rise, before any
//   state depends on the pull speed, continues at another speed; its time limit is the new speed's, and
//   run.h5's scenario names the new speed.
// - After loading, the plates get the kinematics of the saved phase (a velocity profile is set at a
//   phase change, not saved), and run.h5.tmp is reopened at the saved row and snapshot counts.
#include <algorithm>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <type_traits>

#include "pull/pull_run.hpp"
#include "solver/atomic_file.hpp"
#include "solver/error.hpp"
#include "support/binary_io.hpp"
#include "support/format.hpp"

namespace plantdem::pull {

namespace {

constexpr char kPullCheckpointMagic[8] = {'P', 'D', 'P', 'U', 'L', 'L', 'C', 'K'};
// 2: the ledger keeps flags only; 3: the effects' identity after the header, their hook state after the
// world; 4: the active zone's record and the time limit.
constexpr std::uint32_t kPullCheckpointVersion = 4;

std::string num(double v) { return support::format_number("%.4g", v); }

std::filesystem::path checkpoint_file(const PullSpec& spec) {
  return std::filesystem::path(spec.run_dir) / "checkpoint.bin";
}

std::string none_if_empty(const std::string& key) { return key.empty() ? std::string("none") : key; }

}  // namespace

// The protocol's own state, in one order for writing and reading.
template <class Raw, class Vec>
void Pull::protocol_state(Raw& io_raw, Vec& io_vec) {
  int ph = static_cast<int>(phase_);
  io_raw(ph);
  phase_ = static_cast<Phase>(ph);
  io_vec(win_.plate);
  io_vec(win_.plant);
  io_raw(win_.sum_plate);
  io_raw(win_.sum_plant);
  io_raw(win_.pos);
  io_raw(win_.fill);
  io_raw(eta_);
  io_raw(acc_.fl1);
  io_raw(acc_.fl2);
  io_raw(acc_.fc);
  io_raw(acc_.eta);
  io_raw(acc_.vp);
  io_raw(acc_.vq);
  io_raw(acc_.n);
  io_raw(zone_awake_);
  io_raw(zone_samples_);
  io_raw(max_time_);  // set again at the rise
  io_raw(next_sample_);
  io_raw(next_snapshot_);
  io_raw(last_snapshot_step_);
  io_raw(next_checkpoint_);
  io_raw(t_hang_end_);
  io_raw(bonds_soil_);
  io_vec(res_.samples);
  io_raw(res_.t_touch);
  io_raw(res_.t_pull_start);
  io_raw(res_.t_slip_stop);
  io_raw(res_.f_c_slip_stop);
  io_raw(res_.f_l_peak);
  io_raw(res_.t_peak);
  io_raw(res_.t_detach);
  io_raw(res_.detached);
}

// Every checkpoint_interval of simulated time; with interrupt_at, the run stops right after the first
// checkpoint at or after it, as an interrupted run would.
void Pull::checkpoint_if_due(double t) {
  if (!(spec_.checkpoint_interval > 0.0 && t + 1e-12 >= next_checkpoint_)) return;
  while (next_checkpoint_ <= t + 1e-12) next_checkpoint_ += spec_.checkpoint_interval;
  save_checkpoint();
  if (spec_.interrupt_at > 0.0 && t + 1e-12 >= spec_.interrupt_at)
    throw StageError("pull", "interrupted at t = " + num(t) + " s after the checkpoint " +
                                 checkpoint_file(spec_).string() + " (interrupt_at); continue with --resume");
}

void Pull::save_checkpoint() {
  out_->flush();  // the outputs hold at least what the checkpoint says they do
  write_atomically(checkpoint_file(spec_), [&](const std::filesystem::path& tmp) {
    std::ofstream o(tmp, std::ios::binary);
    support::BinaryWriter bw(o);
    bw.bytes(kPullCheckpointMagic, sizeof kPullCheckpointMagic);
    bw.pod(kPullCheckpointVersion);
    bw.pod(spec_.speed);
    bw.pod(static_cast<int>(spec_.mode));
    bw.pod(w_.dt());
    bw.pod(static_cast<std::int64_t>(w_.particles().size()));
    bw.pod(static_cast<std::int64_t>(out_->rows()));
    bw.pod(static_cast<std::int64_t>(out_->snapshots()));
    bw.str(hooks_.key());
    auto r = [&](auto& v) { bw.pod(v); };
    auto v = [&](auto& x) { bw.vec(x); };
    protocol_state(r, v);
    ledger_.save_state(o);
    w_.save_state(o);
    hooks_.save_state(o);
    o.close();
    if (!o) throw StageError("checkpoint", tmp.string() + ": writing failed (disk full?)");
  });
}

void Pull::resume_from_checkpoint() {
  const std::filesystem::path file = checkpoint_file(spec_);
  const std::string where = file.string();
  std::ifstream in(file, std::ios::binary);
  std::int64_t rows = 0, snaps = 0;
  check_checkpoint_header(in, rows, snaps);
  // A cut or oversized vector count is "truncated or corrupt", a cut anywhere else in the protocol state
  // "truncated (protocol state)".
  bool counting = false;
  support::BinaryReader rd(
      in, where,
      [&] { return std::string(counting ? "is truncated or corrupt" : "is truncated (protocol state)"); },
      "rerun without --resume");
  auto r = [&](auto& x) { x = rd.pod<std::decay_t<decltype(x)>>(); };
  auto v = [&](auto& x) {
    counting = true;
    rd.count(x);
    counting = false;
    rd.bytes(x.data(), x.size() * sizeof x[0]);
  };
  protocol_state(r, v);
  ledger_.load_state(in, where);
  w_.load_state(in);
  hooks_.load_state(in, where);
  if (spec_.from_shared_squeeze) {
    // Only the step that started the rise is speed-free: the plates' rise speed is set from the next
    // step on (restore_plate_kinematics), and so is the time limit.
    if (phase_ != Phase::pulling || res_.t_pull_start != w_.time())
      throw InputError(where, "was not written at the start of the rise (t = " + num(w_.time()) + " s)",
                       "share a squeeze only through plantdem pull with several speeds and --clamp-force");
    if (spec_.max_time <= 0.0) max_time_ = rise_time_limit(res_.t_pull_start);
  }
  restore_plate_kinematics();
  if (!spec_.run_dir.empty()) {
    out_ = std::make_unique<io::RunOutput>(io::RunOutput::resume(spec_.run_dir, channels(), rows, snaps));
    if (spec_.from_shared_squeeze) out_->set_scenario(title());
    label_organs();
  }
  say("pull " + num(spec_.speed) + " m/s: resumed at t = " + support::format_number("%.4f", w_.time()) +
      " s (step " + std::to_string(w_.step_count()) + ") from " + where);
}

// Magic, version, the pull's identity and the effects' key; the output's counts into `rows`, `snaps`.
void Pull::check_checkpoint_header(std::istream& in, std::int64_t& rows, std::int64_t& snaps) {
  const std::string where = checkpoint_file(spec_).string();
  // Each part has a reader of its own, so a file cut inside it gets that part's message and fix.
  const std::string not_pull = "is not a plantdem pull checkpoint (wrong magic bytes)";
  const std::string not_pull_fix =
      "give the run folder a `plantdem pull --checkpoint-interval` wrote, or leave out --resume";
  char magic[sizeof kPullCheckpointMagic] = {};
  support::BinaryReader mk(
      in, where, [&] { return not_pull; }, not_pull_fix);
  mk.bytes(magic, sizeof magic);
  if (std::memcmp(magic, kPullCheckpointMagic, sizeof magic) != 0)
    throw InputError(where, not_pull, not_pull_fix);

  std::uint32_t version = 0;
  const auto other_version = [&] {
    return "has checkpoint version " + std::to_string(version) + "; this plantdem reads " +
           std::to_string(kPullCheckpointVersion);
  };
  const std::string other_version_fix = "resume with the plantdem that wrote it, or leave out --resume";
  version = support::BinaryReader(in, where, other_version, other_version_fix).pod<std::uint32_t>();
  if (version != kPullCheckpointVersion) throw InputError(where, other_version(), other_version_fix);

  double speed = 0.0, dt = 0.0;
  int mode = -1;
  std::int64_t n = 0;
  const int size = w_.particles().size();
  const auto other_pull = [&] {
    return "was written by another pull (speed " + num(speed) + " m/s, " + std::to_string(n) +
           " particles, dt " + num(dt) + " s; this one: " + num(spec_.speed) + " m/s, " +
           std::to_string(size) + " particles, dt " + num(w_.dt()) + " s)";
  };
  const std::string other_pull_fix =
      "resume with the plant, options and bed that wrote it, or leave out --resume";
  support::BinaryReader id(in, where, other_pull, other_pull_fix);
  speed = id.pod<double>();
  mode = id.pod<int>();
  dt = id.pod<double>();
  n = id.pod<std::int64_t>();
  rows = id.pod<std::int64_t>();
  snaps = id.pod<std::int64_t>();
  if ((speed != spec_.speed && !spec_.from_shared_squeeze) || mode != static_cast<int>(spec_.mode) || dt != w_.dt() ||
      n != static_cast<std::int64_t>(size))
    throw InputError(where, other_pull(), other_pull_fix);

  std::string key;
  const auto other_effects = [&] {
    return "was written by a pull with other effects (" + none_if_empty(key) +
           "; this one: " + none_if_empty(hooks_.key()) + ")";
  };
  const std::string other_effects_fix = "resume with the effects that wrote it, or leave out --resume";
  support::BinaryReader ek(in, where, other_effects, other_effects_fix);
  const auto key_size = ek.pod<std::uint64_t>();
  key.assign(static_cast<size_t>(std::min<std::uint64_t>(key_size, 1u << 20)), '\0');
  ek.bytes(key.data(), key.size());
  if (key != hooks_.key()) throw InputError(where, other_effects(), other_effects_fix);
}

// The plates' kinematics of the saved phase (as start_rise() and stop_closing() set them).
void Pull::restore_plate_kinematics() {
  if (phase_ == Phase::slip)
    set_plates(spec_.clamp_speed, spec_.speed);
  else if (phase_ == Phase::pulling || phase_ == Phase::hanging)
    set_plates(0.0, spec_.speed);
}

}  // namespace plantdem::pull
