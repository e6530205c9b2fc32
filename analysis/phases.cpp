// Phase segmentation of a clamp-and-pull force record.
//
// The protocol (paper 2.3.1, 3.2-3.3): the plates close on the petiole (F_C rises, F_L stays at its
// baseline); plates and platform rise at the pull speed while the petiole may still slip in the clamp
// (eta = V_plate / V_plant > 1, F_C still rising in the until-no-slip mode); the corm-soil and root
// bonds break (F_L rises to its peak and falls); the corm is dragged out through the soil (F_L decays);
// the plant hangs in the clamp (F_L settles on its weight). The rules below find these from the curves,
// all on F_L smoothed over `smoothing_s` so that bench noise does not move the edges:
//
//   baseline b    median of F_L over the first `baseline_s` of the record
//   peak P, t_P   maximum of smoothed F_L; rise = P - b (must be clearly above the noise)
//   hanging H     median of F_L over the final `tail_fraction` of the record
//   t_pull        first time F_L >= b + rise_fraction * rise              -> clamping = [start, t_pull)
//   slip end      (1) eta present: after the last time before t_P that eta > 1.02 (2 % tolerance for
//                     sensor noise; the paper's criterion is eta falling to 1);
//                 (2) otherwise F_C present and still rising after t_pull: first time F_C reaches
//                     grip_fraction of its maximum (the plates stop closing once the petiole holds);
//                 (3) otherwise the first time F_L reaches b + half_fraction * rise: without eta or a
//                     rising F_C the curves cannot tell slip from loading, so the first half of the rise
//                     is called slip.                                      -> slip = [t_pull, end)
//   breakout end  first time after t_P that F_L <= H + half_fraction * (P - H)
//                                                                           -> breakout = [slip end, ..)
//   hanging start after the last time F_L lies outside H +- max(hang_band (P - H), 3 sigma_smoothed)
//                                              -> extraction = [breakout end, hanging start), hanging after
// A record that ends before F_L has fallen by a fifth of its rise has no extraction or hanging phase;
// breakout then runs to the end. Slip ends no later than t_P so that breakout always holds the peak.
#include "analysis/phases.hpp"

#include <algorithm>
#include <cmath>

#include "solver/error.hpp"

namespace plantdem::analysis {

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

double median_dt(const std::vector<double>& t) {
  std::vector<double> d;
  for (std::size_t i = 1; i < t.size(); ++i) d.push_back(t[i] - t[i - 1]);
  return median(d);
}

/// Samples each side covered by a centred window of `window_s` seconds.
std::size_t half_width(const std::vector<double>& t, double window_s) {
  if (window_s <= 0 || t.size() < 2) return 0;
  const double dt = median_dt(t);
  if (dt <= 0) return 0;
  return std::max<std::size_t>(1, static_cast<std::size_t>(std::lround(0.5 * window_s / dt)));
}

}  // namespace

const char* phase_name(Phase p) {
  switch (p) {
    case Phase::clamping: return "clamping";
    case Phase::slip: return "slip";
    case Phase::breakout: return "breakout";
    case Phase::extraction: return "extraction";
    case Phase::hanging: return "hanging";
  }
  return "?";
}

std::vector<double> smooth(const Series& s, double window_s) {
  const std::size_t n = s.y.size(), h = half_width(s.t, window_s);
  if (h == 0 || n < 3) return s.y;
  std::vector<double> prefix(n + 1, 0.0);
  for (std::size_t i = 0; i < n; ++i) prefix[i + 1] = prefix[i] + s.y[i];
  std::vector<double> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    // The window shrinks symmetrically at the ends so that a ramp is not biased there.
    const std::size_t k = std::min({h, i, n - 1 - i});
    out[i] = (prefix[i + k + 1] - prefix[i - k]) / static_cast<double>(2 * k + 1);
  }
  return out;
}

double noise_sigma(const std::vector<double>& y) {
  if (y.size() < 5) return 0.0;
  std::vector<double> d2;
  d2.reserve(y.size() - 2);
  for (std::size_t i = 1; i + 1 < y.size(); ++i) d2.push_back(y[i + 1] - 2.0 * y[i] + y[i - 1]);
  const double m = median(d2);
  for (auto& v : d2) v = std::abs(v - m);
  return 1.4826 * median(d2) / std::sqrt(6.0);
}

PhaseSegmentation find_phases(const Series& f_l, const Series* f_c, const Series* eta,
                              const PhaseOptions& opt, const std::string& source) {
  PhaseSegmentation seg;
  const std::size_t n = f_l.t.size();
  if (n < 5)
    throw InputError(source, "only " + std::to_string(n) + " samples of F_L: too few to find the pull's phases",
                     "record the whole pull (clamping to hanging)");
  const std::vector<double> s = smooth(f_l, opt.smoothing_s);
  const double t0 = f_l.t.front(), t_end = f_l.t.back();

  std::vector<double> head, tail;
  for (std::size_t i = 0; i < n; ++i) {
    if (f_l.t[i] <= t0 + opt.baseline_s || i == 0) head.push_back(s[i]);
    if (f_l.t[i] >= t_end - opt.tail_fraction * (t_end - t0)) tail.push_back(s[i]);
  }
  seg.baseline = median(head);
  const auto ip = static_cast<std::size_t>(std::max_element(s.begin(), s.end()) - s.begin());
  seg.peak = s[ip];
  seg.t_peak = f_l.t[ip];
  const double rise = seg.peak - seg.baseline;
  const double sigma = noise_sigma(f_l.y);
  if (!(rise > 5.0 * sigma) || rise <= 0.0)
    throw InputError(source, "F_L never rises clearly above its starting level (rise " + std::to_string(rise) +
                                 " N, noise " + std::to_string(sigma) + " N): no pull found",
                     "check that F_L is the pull force and that the record covers the pull");

  std::size_t i_pull = 0;
  while (i_pull < ip && s[i_pull] < seg.baseline + opt.rise_fraction * rise) ++i_pull;
  seg.t_pull = f_l.t[i_pull];
  std::size_t i_half = i_pull;
  while (i_half < ip && s[i_half] < seg.baseline + opt.half_fraction * rise) ++i_half;

  // End of slip, by the first rule the record allows.
  std::size_t i_slip_end = i_half;
  seg.slip_rule = "F_L half rise";
  bool slip_decided = false;
  if (eta != nullptr && eta->t.size() == n) {
    const std::vector<double> e = smooth(*eta, opt.smoothing_s);
    std::size_t last = i_pull;
    bool slipped = false;
    for (std::size_t i = i_pull; i <= ip; ++i)
      if (e[i] > 1.02) last = i + 1, slipped = true;
    i_slip_end = slipped ? last : i_pull;
    seg.slip_rule = "eta";
    slip_decided = true;
  }
  if (!slip_decided && f_c != nullptr && f_c->t.size() == n) {
    const std::vector<double> c = smooth(*f_c, opt.smoothing_s);
    const double c_max = *std::max_element(c.begin(), c.end());
    std::size_t i_grip = 0;
    while (i_grip + 1 < n && c[i_grip] < opt.grip_fraction * c_max) ++i_grip;
    if (c_max > 0 && i_grip > i_pull) {
      i_slip_end = i_grip;
      seg.slip_rule = "F_C plateau";
    }
  }
  i_slip_end = std::clamp(i_slip_end, i_pull, ip);

  const double decay = seg.peak - median(tail);
  const bool has_decay = decay > 0.2 * rise;
  std::size_t i_break_end = n, i_hang = n;
  if (has_decay) {
    seg.hanging_level = median(tail);
    i_break_end = ip;
    while (i_break_end < n && s[i_break_end] > seg.hanging_level + opt.half_fraction * decay) ++i_break_end;
    const double band = std::max(opt.hang_band * decay,
                                 3.0 * sigma / std::sqrt(static_cast<double>(2 * half_width(f_l.t, opt.smoothing_s) + 1)));
    i_hang = i_break_end;
    for (std::size_t i = i_break_end; i < n; ++i)
      if (std::abs(s[i] - seg.hanging_level) > band) i_hang = i + 1;
  } else {
    seg.hanging_level = s.back();
  }

  auto time_at = [&](std::size_t i) { return i < n ? f_l.t[i] : t_end; };
  auto set = [&](Phase p, std::size_t a, std::size_t b) {
    PhaseWindow& w = seg.windows[static_cast<std::size_t>(p)];
    w.phase = p;
    w.t_begin = time_at(a);
    w.t_end = time_at(b);
    w.found = b > a;
  };
  set(Phase::clamping, 0, i_pull);
  set(Phase::slip, i_pull, i_slip_end);
  set(Phase::breakout, i_slip_end, i_break_end);
  set(Phase::extraction, i_break_end, i_hang);
  set(Phase::hanging, i_hang, n);
  return seg;
}

std::optional<Phase> phase_at(const PhaseSegmentation& seg, double t) {
  std::optional<Phase> last;
  for (const auto& w : seg.windows) {
    if (!w.found) continue;
    if (t < w.t_begin) return last;  // before the first found phase, or in a gap: keep the previous
    if (t < w.t_end) return w.phase;
    last = w.phase;
  }
  return last;  // the record's final sample belongs to the last phase
}

}  // namespace plantdem::analysis
