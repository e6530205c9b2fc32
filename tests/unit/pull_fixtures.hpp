#pragma once
// SYNTHETIC clamp-and-pull curves for the compare tests: not measurements and not a model of the plant,
// only curves with the protocol's shape (paper 3.2-3.3) so that phases and errors are known by
// construction. F_C ramps up while the plates close; F_L is a breakout pulse on top of a rise to the
// hanging weight, so it decays to that weight after the peak. Written in the measured-data format with
// `# key = value` conditions, and marked synthetic in the header.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace plantdem::test {

struct SynthPull {
  double speed = 0.3;           ///< m/s
  double clamp_force = 300.0;   ///< N
  bool until_no_slip = false;   ///< F_C keeps rising after the pull starts (paper 3.2) instead of a set force
  double t_clamp0 = 0.08, t_clamp1 = 0.20;  ///< s: plates close, F_C ramps 0 -> clamp force
  double t_pull = 0.25;         ///< s: the platform starts to rise
  double pulse = 200.0;         ///< N: breakout pulse height above the weight curve
  double weight = 15.0;         ///< N: the hanging plant
  double breakout_scale = 1.0;  ///< multiplies the pulse: 0.77 makes a model 23 % low at breakout

  /// s: pull start to peak; faster pulls break out sooner.
  double tau() const { return 0.02 / speed + 0.02; }
  double t_grip() const { return t_pull + 0.1; }  ///< until_no_slip: the plates stop closing

  double f_l(double t) const {
    const double u = t - t_pull;
    if (u <= 0) return 0.0;
    const double x = u / tau();
    return weight * (1.0 - std::exp(-u / 0.05)) + breakout_scale * pulse * x * x * std::exp(2.0 * (1.0 - x));
  }
  double f_c(double t) const {
    const double t1 = until_no_slip ? t_grip() : t_clamp1;
    if (t <= t_clamp0) return 0.0;
    if (t >= t1) return clamp_force;
    const double x = (t - t_clamp0) / (t1 - t_clamp0);
    return clamp_force * x * x * (3.0 - 2.0 * x);  // smoothstep: the plates meet the petiole gently
  }
};

struct CsvOptions {
  double rate_hz = 1000.0;
  double t_end = 2.5;          ///< s, in the file's clock
  double clock_shift = 0.0;    ///< s: file time = curve time + clock_shift (the bench started earlier)
  double noise = 0.0;          ///< N: white noise sigma
  double offset_l = 0.0, offset_c = 0.0;  ///< N: load-cell zero offsets
  unsigned seed = 1;
  bool f_l_in_kn = false;      ///< write F_L_kN instead of F_L_N
  bool with_f_c = true;
  std::vector<std::string> extra_header;  ///< more `# key = value` lines
};

inline std::string pull_csv(const SynthPull& p, const CsvOptions& o) {
  std::mt19937 rng(o.seed);
  std::normal_distribution<double> n01(0.0, 1.0);
  std::ostringstream s;
  s.precision(10);
  s << "# synthetic = true (test fixture curves, not measured)\n";
  s << "# pull_speed_m_s = " << p.speed << "\n";
  if (p.until_no_slip) s << "# clamp_mode = until_no_slip\n";
  else s << "# clamp_force_N = " << p.clamp_force << "\n";
  s << "# sample_rate_Hz = " << o.rate_hz << "\n";
  for (const auto& h : o.extra_header) s << h << "\n";
  s << "time_s," << (o.f_l_in_kn ? "F_L_kN" : "F_L_N") << (o.with_f_c ? ",F_C_N" : "") << "\n";
  const int n = static_cast<int>(std::lround(o.t_end * o.rate_hz));
  for (int i = 0; i <= n; ++i) {
    const double t = i / o.rate_hz;
    const double fl = p.f_l(t - o.clock_shift) + o.offset_l + o.noise * n01(rng);
    s << t << "," << (o.f_l_in_kn ? fl / 1000.0 : fl);
    if (o.with_f_c) s << "," << p.f_c(t - o.clock_shift) + o.offset_c + o.noise * n01(rng);
    s << "\n";
  }
  return s.str();
}

inline void write_file(const std::filesystem::path& f, const std::string& text) {
  std::filesystem::create_directories(f.parent_path());
  std::ofstream(f) << text;
}

/// Bench-like file: 1 kHz, noise, offsets, a clock that starts 0.07 s before the simulation's.
inline CsvOptions bench_options(unsigned seed) {
  CsvOptions o;
  o.rate_hz = 1000.0;
  o.clock_shift = 0.07;
  o.noise = 1.0;
  o.offset_l = 3.0;
  o.offset_c = 2.0;
  o.seed = seed;
  return o;
}

/// Simulation-like file: the paper's 0.005 s save interval, no noise, its own clock.
inline CsvOptions sim_options() {
  CsvOptions o;
  o.rate_hz = 200.0;
  return o;
}

}  // namespace plantdem::test
