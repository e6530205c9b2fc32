#pragma once
// The HDF5 output of `plantdem run`: RUN_DIR/run.h5 with the sensor time series and the particle
// snapshots, and the RUN_DIR/run.xdmf sidecar that lets ParaView open the snapshots as a time series.
// Layout in docs/scenario-format.md ("run.h5"); kRunFormatName / kRunSchemaVersion are its root
// attributes.
//
// Crash safety: the file is written as RUN_DIR/run.h5.tmp and renamed to run.h5 by finish(), so an
// interrupted run never replaces the run.h5 of an earlier complete run with a partial one. The
// temporary is also flushed (H5Fflush: every object and the superblock on disk) at each snapshot and
// at each checkpoint, so the temporary as of the last checkpoint is a complete HDF5 file that
// `plantdem run --resume` reopens, trims back to the checkpoint and continues (resume()). Sensor rows
// are buffered in memory between flushes and written as one block per channel.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "solver/world.hpp"

namespace plantdem::io {

inline constexpr const char* kRunFormatName = "plantdem-run";
inline constexpr int kRunSchemaVersion = 1;

/// Unit of a sensor channel from its name's suffix (`_J` J, `_N` N, `_Nm` N m, `_m` m; counts and
/// ratios "1").
std::string channel_unit(const std::string& channel);

class RunOutput {
 public:
  /// Starts a new output in run_dir (replacing an earlier run.h5.tmp). `channels` are the sensor
  /// columns after time and step; `scenario` and `time_step` are stored as root attributes.
  static RunOutput create(const std::filesystem::path& run_dir, const std::vector<std::string>& channels,
                          const std::string& scenario, double time_step);
  /// Reopens the output of an interrupted run (run.h5.tmp, else the finished run.h5, copied to the
  /// temporary) and trims it to `rows` sensor rows and `snapshots` snapshots, the counts at the
  /// checkpoint being resumed. InputError when the file is missing, unreadable, of other channels, or
  /// holds fewer rows or snapshots than the checkpoint.
  static RunOutput resume(const std::filesystem::path& run_dir, const std::vector<std::string>& channels,
                          long rows, long snapshots);

  RunOutput(RunOutput&&) noexcept;
  RunOutput& operator=(RunOutput&&) noexcept;
  ~RunOutput();  ///< closes the temporary without renaming it (an unfinished run stays run.h5.tmp)

  /// One sensor row: time s, step, one value per channel (buffered until the next flush).
  void append_row(double time, long step, const std::vector<double>& values);
  /// Writes a snapshot of the world (/snapshots/NNNNNN) and flushes the file.
  void snapshot(const dem::World& w);
  /// A per-particle integer label written with every later snapshot as /snapshots/NNNNNN/<name> (and
  /// shown by the XDMF sidecar as a particle attribute), e.g. the organ of each particle; `names[k]`
  /// names the value k and is stored once as the root dataset <name>_names. The world's particle count
  /// must equal values.size() at each snapshot (StageError otherwise).
  void set_particle_label(const std::string& name, std::vector<int> values, std::vector<std::string> names);
  /// Replaces the scenario attribute (a run resumed under another name: a sweep's shared squeeze).
  void set_scenario(const std::string& scenario);
  /// Writes the buffered rows and flushes the file to disk.
  void flush();
  long rows() const;       ///< sensor rows written or buffered
  long snapshots() const;  ///< snapshots written
  /// Writes the buffered rows, closes the file, renames run.h5.tmp -> run.h5 and writes run.xdmf.
  void finish();

 private:
  struct Impl;
  explicit RunOutput(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Thread safety: the HDF5 library is the serial build, so every RunOutput call (and write_run_xdmf)
// holds one process-wide lock; runs in parallel threads (several pull speeds) may each own a RunOutput.

/// Writes the XDMF 3 sidecar of a run file: a temporal collection with, per snapshot, the particles
/// (Polyvertex with velocity, angular velocity, radius, material, body and any particle label set with
/// RunOutput::set_particle_label), the bonds (Polyline cells
/// of two particles with their intact flag) and the geometry reference points. The arrays stay in the
/// HDF5 file, referenced by its file name relative to the sidecar's folder.
void write_run_xdmf(const std::filesystem::path& xdmf_file, const std::filesystem::path& h5_file);

}  // namespace plantdem::io
