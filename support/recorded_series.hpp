#pragma once
// One recorded pull as sensor series: what a bench CSV holds once read and what a simulated pull hands
// to the comparison, calibration and diagnosis. Data types only; reading files and comparing curves
// live with analysis (analysis/compare.hpp keeps these names in its own namespace).
//
// Rationale.
// - Below both the pull and the analysis: the pull writes recordings and the analysis reads them, and
//   neither has to depend on the other for the type they exchange.
// - Channels are in SI, keyed by quantity ("F_L", "F_C", "eta"); the units as written are kept beside
//   them for messages. A condition (pull speed, clamp mode, clamp force) decides which simulated run a
//   measured curve is compared with; two conditions are equal when their speeds and forces agree to 0.1 %.
#include <map>
#include <string>
#include <vector>

namespace plantdem::support {

/// A sampled curve: times (s, strictly increasing) and values (N or other channel unit).
struct Series {
  std::vector<double> t, y;
};

enum class ClampMode {
  fixed_force,    ///< the plates hold a set clamp force (paper 3.3: 300 N)
  until_no_slip,  ///< the plates close until eta falls to 1, then stop (paper 3.2)
};

/// The conditions that decide which simulated run a measured curve is compared with.
struct PullCondition {
  double pull_speed = 0.0;  ///< m/s
  ClampMode clamp_mode = ClampMode::until_no_slip;
  double clamp_force = 0.0;                       ///< N; set value in fixed_force mode, unused otherwise
  bool operator==(const PullCondition& o) const;  ///< speeds and forces equal to 0.1 %
  bool operator<(const PullCondition& o) const;   ///< by speed, then mode, then force
  /// "0.5 m/s", with the clamp setting when `with_clamp` ("0.5 m/s, 300 N clamp").
  std::string label(bool with_clamp) const;
};

struct Recording {
  std::string source;                         ///< file path, for messages
  int header_line = 0;                        ///< line of the column names
  int condition_line = 0;                     ///< line of the pull-speed condition
  std::map<std::string, std::string> header;  ///< every `# key = value` as written
  PullCondition condition;
  std::vector<double> t;  ///< s, strictly increasing
  /// Channels in SI by quantity ("F_L", "F_C", "eta", ...). F_L is present in every recording (summed
  /// from F_L1 + F_L2 when only the two load cells are given).
  std::map<std::string, std::vector<double>> channels;
  std::map<std::string, std::string> units;  ///< unit as written, by quantity (time under "time")

  bool has(const std::string& quantity) const { return channels.count(quantity) > 0; }
  /// The channel against t; InputError naming source:header_line when the recording lacks it.
  Series series(const std::string& quantity) const;
};

}  // namespace plantdem::support
