#pragma once
// Phases of a clamp-and-pull test (paper 2.3.1, 3.2, 3.3), found from the force curves themselves so
// that a bench file needs no hand-made annotations. The rules live in phases.cpp's opening comment.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "analysis/metrics.hpp"

namespace plantdem::analysis {

enum class Phase { clamping, slip, breakout, extraction, hanging };
inline constexpr std::array<Phase, 5> kPhases = {Phase::clamping, Phase::slip, Phase::breakout,
                                                 Phase::extraction, Phase::hanging};
const char* phase_name(Phase p);

/// One phase's time window [t_begin, t_end) (the last phase includes t_end). `found` is false when
/// the curve shows no such phase (e.g. the record ends before the plant hangs); its window is then empty.
struct PhaseWindow {
  Phase phase = Phase::clamping;
  double t_begin = 0.0, t_end = 0.0;  ///< s, in the clock of the curves passed in
  bool found = false;
};

struct PhaseOptions {
  double smoothing_s = 0.02;     ///< s: width of the centred moving average applied before the rules
  double rise_fraction = 0.05;   ///< of the F_L rise (peak - baseline): the pull has started
  double half_fraction = 0.5;    ///< of the rise / of the decay: edges of the breakout window
  double grip_fraction = 0.95;   ///< of the F_C plateau: the clamp holds (end of slip)
  double hang_band = 0.05;       ///< of (peak - hanging level): F_L has settled to the hanging weight
  double tail_fraction = 0.1;    ///< final part of the record whose median is the hanging level
  double baseline_s = 0.02;      ///< s: start of the record whose median is the F_L baseline
};

struct PhaseSegmentation {
  std::array<PhaseWindow, 5> windows{};  ///< in kPhases order, contiguous where found
  double baseline = 0.0;        ///< N: F_L before the pull
  double peak = 0.0;            ///< N: smoothed F_L maximum
  double t_peak = 0.0;          ///< s
  double hanging_level = 0.0;   ///< N: F_L at the end of the record (the hanging plant's weight)
  double t_pull = 0.0;          ///< s: F_L starts to rise
  std::string slip_rule;        ///< which rule ended the slip phase ("eta", "F_C plateau", "F_L half rise")

  const PhaseWindow& operator[](Phase p) const { return windows[static_cast<std::size_t>(p)]; }
};

/// Centred moving average over `window_s` seconds (at least one sample each side when window_s > 0).
std::vector<double> smooth(const Series& s, double window_s);

/// Robust estimate of white measurement noise (standard deviation, channel unit) from second
/// differences: 1.4826 MAD(d2) / sqrt(6). Smooth force curves contribute little to d2 at bench rates.
double noise_sigma(const std::vector<double>& y);

/// Finds the phases from the pull force F_L, with the clamp force F_C and the slip ratio eta when the
/// record has them (nullptr otherwise). Throws InputError (where = `source`) when F_L never rises.
PhaseSegmentation find_phases(const Series& f_l, const Series* f_c, const Series* eta,
                              const PhaseOptions& opt, const std::string& source);

/// The phase holding time t (windows are half-open; the record's last sample goes to the last phase).
/// Empty before the first found phase.
std::optional<Phase> phase_at(const PhaseSegmentation& seg, double t);

}  // namespace plantdem::analysis
