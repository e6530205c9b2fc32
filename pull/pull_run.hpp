#pragma once
// One clamp-and-pull run as an object: the world it builds, the protocol's state, and one method per
// phase. run_pull (pull/protocol.hpp) validates the input, builds a Pull and runs it; the protocol, its
// sensors and its checks are described there.
//
// Rationale.
// - Set-up (the constructor): materials and trough walls, the two plates, the plant, the soil of the
//   settled bed, the soil-plant bonds, the velocity monitors and the effects' hooks, in that order (the
//   order fixes the particle, geometry and bond indices, and with them every result bit).
// - Each step: the hooks, the engine step, the bond ledger, then the sensors (the slip-ratio window and
//   the sample sums), then the phase's rule: approach() until both plates touch (start_rise()),
//   clamp() while the plates close and rise until the slip ratio has fallen to 1 (stop_closing()), then
//   the pull until sample() finds the plant out (start_hang()), then the hang until its time is up.
//   Snapshots, samples and checkpoints follow, in that order.
// - Checkpoints (pull_checkpoint.cpp): everything a resumed run needs to continue bit-identically, in one
//   order for writing and reading (protocol_state()).
#include <chrono>
#include <cstdint>
#include <istream>
#include <memory>
#include <string>
#include <vector>

#include "pull/bond_ledger.hpp"
#include "pull/clamp_site.hpp"
#include "pull/effect_hooks.hpp"
#include "pull/protocol.hpp"
#include "pull/soil_bed.hpp"
#include "solver/io/run_output.hpp"
#include "solver/world.hpp"

namespace plantdem::pull {

class Pull {
 public:
  /// Builds the world of the pull (input already validated by validate_pull).
  Pull(const Model& plant, const SettledBed& bed, const BinConfig& cfg, const PullSpec& spec,
       const std::string& model_where, const Progress& progress);
  Pull(const Pull&) = delete;
  Pull& operator=(const Pull&) = delete;

  /// Starts (or resumes from the checkpoint), steps until the run ends and returns its result.
  PullResult run();

 private:
  enum class Phase { approach, slip, pulling, hanging };

  /// Running window of the plate and plant speeds over `eta_window`: the slip ratio's mean speeds.
  struct SlipWindow {
    std::vector<double> plate, plant;
    double sum_plate = 0.0, sum_plant = 0.0;
    int pos = 0, fill = 0;
  };
  /// Sums over the current sample interval of what the sensors report as interval means.
  struct SampleSums {
    double fl1 = 0, fl2 = 0, fc = 0, eta = 0, vp = 0, vq = 0;
    int n = 0;
  };

  // Set-up, in the order the constructor calls them.
  void add_plates();
  void add_plant_and_soil();
  void bond_soil_to_plant();
  void set_up_monitors();
  HookSite hook_site() const;
  void set_up_slip_window();

  // Start and end.
  void start_fresh();
  void open_output();
  void label_organs();
  bool step();
  void finish();
  void tally_bonds();
  void weigh_hanging_load();
  void check_bookkeeping();

  // Sensors.
  dem::Vec3 plate_force(int side) const;
  double plant_speed() const;
  void read_slip_ratio(double v_plate, double v_plant);
  void add_to_sums(const dem::Vec3& fl, const dem::Vec3& fr, double f_c, double v_plate, double v_plant);
  double corm_bottom() const;
  int soil_intact() const;
  int anchoring() const;
  double total_mass() const;
  double plant_mass() const;

  // Phases.
  void set_plates(double vx, double vz);
  double closing_gap() const;
  void approach(double t, const dem::Vec3& fl, const dem::Vec3& fr, double f_c);
  void start_rise(double t);
  double rise_time_limit(double t) const;
  void clamp(double t, double f_c);
  void stop_closing(double t, double f_c);
  void start_hang(const Sample& s);

  // Sampling, snapshots, progress.
  Sample read_sample(bool means);
  void record_sample(bool means);
  bool sample(double t);
  void snapshot_if_due(double t);
  void report_progress(double t, const Sample& s, double f_l);

  // Checkpoints (pull_checkpoint.cpp).
  template <class Raw, class Vec>
  void protocol_state(Raw& io_raw, Vec& io_vec);
  void checkpoint_if_due(double t);
  void save_checkpoint();
  void resume_from_checkpoint();
  void check_checkpoint_header(std::istream& in, std::int64_t& rows, std::int64_t& snaps);
  void restore_plate_kinematics();

  void say(const std::string& s) const;
  /// run.h5's scenario attribute: speed, clamp mode, configuration.
  std::string title() const;
  /// run.h5's sensor series: the CSV's channels.
  static const std::vector<std::string>& channels();

  // Inputs.
  const Model& plant_;
  const SettledBed& bed_;
  const BinConfig& cfg_;
  const PullSpec& spec_;
  const std::string& model_where_;
  const Progress& progress_;
  const PlateSpec& ps_;

  // The world and what the set-up found.
  PullResult res_;
  ClampSite site_;
  Vec3 off_;              // plant frame origin in the trough
  double surface_ = 0.0;  // m, soil surface in the trough frame
  dem::World w_;
  MaterialMap mats_;
  int plate_[2] = {-1, -1};
  double z_plate0_ = 0.0;  // m, plate centre height at the start
  BondLedger ledger_;
  int soil_corm_ = -1, soil_petiole_ = -1;  // ledger kinds of the soil-plant bonds
  std::vector<int> pidx_;                   // world index of every model particle
  int first_soil_ = 0, nsoil_ = 0;
  std::vector<int> group_;  // petiole particles between the plates (paper Figure 8's velocity monitors)
  std::vector<int> corm_;
  double group_mass_ = 0.0;
  EffectHooks hooks_;
  double depth_ = 0.0, t_approach_ = 0.0, max_time_ = 0.0;  // m, s, s
  double min_gap_ = 0.0;  // m, plates closer than this have closed past the petiole
  std::unique_ptr<io::RunOutput> out_;
  bool snapshots_ = false;

  // The protocol's state (what a checkpoint holds, with res_).
  Phase phase_ = Phase::approach;
  int window_ = 1;  // steps in the slip-ratio window
  SlipWindow win_;
  double eta_ = 0.0;
  SampleSums acc_;
  double next_sample_ = 0.0, next_snapshot_ = 0.0;
  long last_snapshot_step_ = -1;
  double next_checkpoint_ = 0.0;
  double t_hang_end_ = 0.0;
  int bonds_soil_ = 0;

  // Wall clock of the progress lines.
  std::chrono::steady_clock::time_point wall0_, last_say_;
  double t_wall0_ = 0.0;
  // The active zone's record: the sum over samples of the awake soil fraction, and the sample count.
  double zone_awake_ = 0.0;
  long zone_samples_ = 0;
};

}  // namespace plantdem::pull
