#include "calibration/surrogate.hpp"

#include <cmath>
#include <sstream>

#include "solver/atomic_file.hpp"
#include "solver/error.hpp"

namespace plantdem::calibration {

namespace {

constexpr double kDt = 0.002;      // s, sample interval
constexpr double kTouch = 0.05;    // s
constexpr double kPullDelay = 0.05;// s after the touch
constexpr double kClamp = 300.0;   // N
constexpr double kHang = 10.0;     // N
constexpr double kArea = 1e-3;     // m^2
constexpr double kFall = 0.010;    // m of rise over which F_L falls after breakout

double value_of(const std::map<std::string, double>& p, const std::string& name) {
  const auto it = p.find(name);
  if (it != p.end()) return it->second;
  for (const auto& q : surrogate_params())
    if (q.name == name) return q.value;
  throw std::logic_error("surrogate: no parameter " + name);
}

}  // namespace

std::vector<ParamInfo> surrogate_params() {
  return {{"X1", "N/m^3", 1.0e9, 1.2e10, 8.15e9},
          {"X2", "Pa", 5.0e8, 1.5e9, 1.22e9},
          {"X3", "N/m^3", 5.0e5, 1.0e7, 6.65e6},
          {"X4", "Pa", 1.0e4, 1.6e5, 1.18e5},
          {"X5", "-", 1.0e5, 1.0e7, 4.15e6}};
}

analysis::Recording surrogate_curves(const std::map<std::string, double>& params, const analysis::PullCondition& c) {
  for (const auto& [k, v] : params) {
    bool known = false;
    for (const auto& q : surrogate_params())
      if (q.name == k) known = !(v < q.min || v > q.max);
    if (!known) throw InputError("surrogate", "parameter " + k + " unknown or outside its range", "use X1-X5 in Table 3's ranges");
  }
  if (!(c.pull_speed > 0.0)) throw InputError("surrogate", "pull speed must be positive", "give a speed above 0");
  const double x1 = value_of(params, "X1"), x2 = value_of(params, "X2"), x3 = value_of(params, "X3"),
               x4 = value_of(params, "X4");
  const double tau_c = 0.1 * (8e9 / x1);
  const double relax = 0.4 * (1e9 / x2);
  const double d = x4 / x3;
  const double peak = x4 * kArea;
  const double t_pull = kTouch + kPullDelay;
  const double t_end = t_pull + (d + 6.0 * kFall) / c.pull_speed + 0.1;
  analysis::Recording r;
  r.source = "analytic surrogate";
  r.condition = c;
  auto& fl = r.channels["F_L"];
  auto& fc = r.channels["F_C"];
  const auto n = static_cast<std::size_t>(std::ceil(t_end / kDt)) + 1;
  for (std::size_t i = 0; i < n; ++i) {
    const double t = static_cast<double>(i) * kDt;
    r.t.push_back(t);
    double f_c = 0.0;
    if (t > kTouch) {
      const double s = t - kTouch;
      f_c = kClamp * (1.0 - std::exp(-s / tau_c)) * (1.0 - relax * (1.0 - std::exp(-s / 0.2)));
    }
    double f_l = 0.0;
    if (t > t_pull) {
      const double u = c.pull_speed * (t - t_pull);
      f_l = u < d ? peak * std::pow(u / d, 1.5) : kHang + (peak - kHang) * std::exp(-(u - d) / kFall);
    }
    fc.push_back(f_c);
    fl.push_back(f_l);
  }
  r.units = {{"time", "s"}, {"F_L", "N"}, {"F_C", "N"}};
  return r;
}

void write_surrogate_bench(const std::map<std::string, double>& params, double pull_speed,
                           const std::filesystem::path& csv) {
  analysis::PullCondition c;
  c.pull_speed = pull_speed;
  const auto r = surrogate_curves(params, c);
  std::ostringstream s;
  s.precision(10);
  s << "# synthetic = true (closed-form surrogate curves of calibration/surrogate.hpp, not measured)\n";
  s << "# pull_speed_m_s = " << pull_speed << "\n";
  s << "# clamp_mode = until_no_slip\n";
  for (const auto& [k, v] : params) s << "# surrogate_" << k << " = " << v << "\n";
  s << "time_s,F_L_N,F_C_N\n";
  for (std::size_t i = 0; i < r.t.size(); ++i)
    s << r.t[i] << "," << r.channels.at("F_L")[i] << "," << r.channels.at("F_C")[i] << "\n";
  write_text_atomically(csv, s.str());
}

std::vector<analysis::Recording> SurrogateModel::run(const std::vector<Job>& jobs) const {
  std::vector<analysis::Recording> out;
  out.reserve(jobs.size());
  for (const auto& j : jobs) {
    if (!j.effects.empty())
      throw InputError("surrogate", "the analytic surrogate has no effects to switch on",
                       "calibrate model parameters (X1-X5) only");
    out.push_back(surrogate_curves(j.params, j.condition));
  }
  return out;
}

}  // namespace plantdem::calibration
