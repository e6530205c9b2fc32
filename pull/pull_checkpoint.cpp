// The pull's checkpoint: run_dir/checkpoint.bin, written atomically after a whole step, read on resume.
//
// Rationale.
// - Layout: magic, version, the pull's identity (speed, clamp mode, time step, particle count), the
//   output's row and snapshot counts, the effects' key; then the protocol's own state
//   (protocol_state()), the bond ledger, the world (World::save_state) and the effects' hook state.
//   Raw little-endian values: one machine's checkpoint, as the world's own.
// - A checkpoint of another pull (other speed, mode, step, particle count or effects) is refused naming
//   both, not resumed into a different run.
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
#include "support/format.hpp"

namespace plantdem::pull {

namespace {

constexpr char kPullCheckpointMagic[8] = {'P', 'D', 'P', 'U', 'L', 'L', 'C', 'K'};
// 2: the ledger keeps flags only; 3: the effects' identity after the header, their hook state after the
// world.
constexpr std::uint32_t kPullCheckpointVersion = 3;

std::string num(double v) { return support::format_number("%.4g", v); }

template <class T>
void put_raw(std::ostream& o, const T& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  o.write(reinterpret_cast<const char*>(&v), sizeof v);
}
template <class T>
void get_raw(std::istream& in, T& v) {
  static_assert(std::is_trivially_copyable_v<T>);
  in.read(reinterpret_cast<char*>(&v), sizeof v);
}
template <class T>
void put_vec(std::ostream& o, const std::vector<T>& v) {
  put_raw(o, static_cast<std::uint64_t>(v.size()));
  o.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
}
template <class T>
void get_vec(std::istream& in, std::vector<T>& v, const std::string& where) {
  std::uint64_t n = 0;
  get_raw(in, n);
  if (!in || n > (std::uint64_t{1} << 32))
    throw InputError(where, "is truncated or corrupt", "rerun without --resume");
  v.resize(static_cast<size_t>(n));
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
}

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
    o.write(kPullCheckpointMagic, sizeof kPullCheckpointMagic);
    put_raw(o, kPullCheckpointVersion);
    put_raw(o, spec_.speed);
    put_raw(o, static_cast<int>(spec_.mode));
    put_raw(o, w_.dt());
    put_raw(o, static_cast<std::int64_t>(w_.particles().size()));
    put_raw(o, static_cast<std::int64_t>(out_->rows()));
    put_raw(o, static_cast<std::int64_t>(out_->snapshots()));
    put_raw(o, static_cast<std::uint64_t>(hooks_.key().size()));
    o.write(hooks_.key().data(), static_cast<std::streamsize>(hooks_.key().size()));
    auto r = [&](auto& v) { put_raw(o, v); };
    auto v = [&](auto& x) { put_vec(o, x); };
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
  auto r = [&](auto& v) { get_raw(in, v); };
  auto v = [&](auto& x) { get_vec(in, x, where); };
  protocol_state(r, v);
  if (!in) throw InputError(where, "is truncated (protocol state)", "rerun without --resume");
  ledger_.load_state(in, where);
  w_.load_state(in);
  hooks_.load_state(in, where);
  restore_plate_kinematics();
  if (!spec_.run_dir.empty()) {
    out_ = std::make_unique<io::RunOutput>(io::RunOutput::resume(spec_.run_dir, channels(), rows, snaps));
    label_organs();
  }
  say("pull " + num(spec_.speed) + " m/s: resumed at t = " + support::format_number("%.4f", w_.time()) +
      " s (step " + std::to_string(w_.step_count()) + ") from " + where);
}

// Magic, version, the pull's identity and the effects' key; the output's counts into `rows`, `snaps`.
void Pull::check_checkpoint_header(std::istream& in, std::int64_t& rows, std::int64_t& snaps) {
  const std::string where = checkpoint_file(spec_).string();
  char magic[sizeof kPullCheckpointMagic] = {};
  in.read(magic, sizeof magic);
  if (!in || std::memcmp(magic, kPullCheckpointMagic, sizeof magic) != 0)
    throw InputError(
        where, "is not a plantdem pull checkpoint (wrong magic bytes)",
        "give the run folder a `plantdem pull --checkpoint-interval` wrote, or leave out --resume");
  std::uint32_t version = 0;
  double speed = 0.0, dt = 0.0;
  int mode = -1;
  std::int64_t n = 0;
  get_raw(in, version);
  if (version != kPullCheckpointVersion)
    throw InputError(where,
                     "has checkpoint version " + std::to_string(version) + "; this plantdem reads " +
                         std::to_string(kPullCheckpointVersion),
                     "resume with the plantdem that wrote it, or leave out --resume");
  get_raw(in, speed);
  get_raw(in, mode);
  get_raw(in, dt);
  get_raw(in, n);
  get_raw(in, rows);
  get_raw(in, snaps);
  const int size = w_.particles().size();
  if (!in || speed != spec_.speed || mode != static_cast<int>(spec_.mode) || dt != w_.dt() ||
      n != static_cast<std::int64_t>(size))
    throw InputError(where,
                     "was written by another pull (speed " + num(speed) + " m/s, " + std::to_string(n) +
                         " particles, dt " + num(dt) + " s; this one: " + num(spec_.speed) + " m/s, " +
                         std::to_string(size) + " particles, dt " + num(w_.dt()) + " s)",
                     "resume with the plant, options and bed that wrote it, or leave out --resume");
  std::uint64_t key_size = 0;
  get_raw(in, key_size);
  std::string key(static_cast<size_t>(std::min<std::uint64_t>(key_size, 1u << 20)), '\0');
  in.read(key.data(), static_cast<std::streamsize>(key.size()));
  if (!in || key != hooks_.key())
    throw InputError(where,
                     "was written by a pull with other effects (" + none_if_empty(key) +
                         "; this one: " + none_if_empty(hooks_.key()) + ")",
                     "resume with the effects that wrote it, or leave out --resume");
}

// The plates' kinematics of the saved phase (as start_rise() and stop_closing() set them).
void Pull::restore_plate_kinematics() {
  if (phase_ == Phase::slip)
    set_plates(spec_.clamp_speed, spec_.speed);
  else if (phase_ == Phase::pulling || phase_ == Phase::hanging)
    set_plates(0.0, spec_.speed);
}

}  // namespace plantdem::pull
