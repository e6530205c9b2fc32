#include "calibration/evaluator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <fstream>
#include <nlohmann/json.hpp>

#include "solver/atomic_file.hpp"
#include "solver/error.hpp"
#include "support/format.hpp"

namespace plantdem::calibration {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr int kScoreFields = 6;

void pack(const JobScore& s, double* out) {
  // 0.0 + v: the same value on every rank and in a serial run (no negative zero survives the MPI sum).
  out[0] = 0.0 + s.r_c, out[1] = 0.0 + s.r_l, out[2] = 0.0 + s.nrmse_c;
  out[3] = 0.0 + s.nrmse_l, out[4] = 0.0 + s.f_c, out[5] = 0.0 + s.f_l;
}
JobScore unpack(const double* in) { return {in[0], in[1], in[2], in[3], in[4], in[5]}; }

json score_json(const JobScore& s) {
  return {{"R_C", s.r_c}, {"R_L", s.r_l}, {"NRMSE_C", s.nrmse_c}, {"NRMSE_L", s.nrmse_l}, {"F_C", s.f_c}, {"F_L", s.f_l}};
}
JobScore score_from(const json& j) {
  return {j.at("R_C").get<double>(),     j.at("R_L").get<double>(), j.at("NRMSE_C").get<double>(),
          j.at("NRMSE_L").get<double>(), j.at("F_C").get<double>(), j.at("F_L").get<double>()};
}

/// Pearson r of F_L at a time shift (measured time - shift on the simulated clock), over the overlap.
double r_at_shift(const analysis::Series& m, const analysis::Series& s, double shift) {
  std::vector<double> t, y;
  for (std::size_t i = 0; i < m.t.size(); ++i) {
    const double ts = m.t[i] - shift;
    if (ts >= s.t.front() && ts <= s.t.back()) t.push_back(ts), y.push_back(m.y[i]);
  }
  if (t.size() < 3) return -1.0;
  return analysis::pearson(y, analysis::resample(s, t));
}

/// The grid search's shift refined between its neighbours (golden section): the index then varies
/// continuously with the parameters instead of jumping with the shift grid, which a trust-region
/// optimizer needs near the optimum, where a Pearson index is flat to second order.
double refined_shift(const analysis::Series& m, const analysis::Series& s, double s0, double res) {
  const double g = 0.5 * (std::sqrt(5.0) - 1.0);
  double a = s0 - res, b = s0 + res;
  double c = b - g * (b - a), d = a + g * (b - a);
  double fc = r_at_shift(m, s, c), fd = r_at_shift(m, s, d);
  for (int k = 0; k < 40; ++k) {
    if (fc > fd) {
      b = d, d = c, fd = fc;
      c = b - g * (b - a);
      fc = r_at_shift(m, s, c);
    } else {
      a = c, c = d, fc = fd;
      d = a + g * (b - a);
      fd = r_at_shift(m, s, d);
    }
  }
  const double best = 0.5 * (a + b);
  return r_at_shift(m, s, best) >= r_at_shift(m, s, s0) ? best : s0;
}

}  // namespace

std::string point_key(const Point& p) {
  std::string k;
  for (double v : p) k += (k.empty() ? "" : ",") + support::exact(v);
  return k;
}

JobScore score_job(const analysis::Recording& simulated, const std::vector<const analysis::Recording*>& measured) {
  JobScore s;
  if (measured.empty()) return s;
  const analysis::Series s_l = simulated.series("F_L"), s_c = simulated.series("F_C");
  analysis::AlignOptions align;
  align.max_shift = 0.5;
  align.shift_resolution = 1e-3;
  for (const auto* m : measured) {
    // One time shift for both channels, from the pulling force (the clamp curve is flat for long spans).
    const analysis::Series m_l = m->series("F_L"), m_c = m->series("F_C");
    const double shift = refined_shift(m_l, s_l, analysis::estimate_shift(m_l, s_l, align), align.shift_resolution);
    auto shifted = [&](analysis::Series x) {
      for (auto& t : x.t) t -= shift;
      return x;
    };
    analysis::AlignOptions none = align;
    none.max_shift = 0.0;
    const auto ml = analysis::compare_curves(shifted(m_l), s_l, none);
    const auto mc = analysis::compare_curves(shifted(m_c), s_c, none);
    s.r_l += ml.pearson_r, s.nrmse_l += ml.nrmse;
    s.r_c += mc.pearson_r, s.nrmse_c += mc.nrmse;
  }
  const double n = static_cast<double>(measured.size());
  s.r_c /= n, s.r_l /= n, s.nrmse_c /= n, s.nrmse_l /= n;
  s.f_c = s_c.y.empty() ? 0.0 : *std::max_element(s_c.y.begin(), s_c.y.end());
  s.f_l = s_l.y.empty() ? 0.0 : *std::max_element(s_l.y.begin(), s_l.y.end());
  return s;
}

void finish_evaluation(Evaluation& e, const IndexSpec& index) {
  e.r_c = e.r_l = e.nrmse_c = e.nrmse_l = e.f_c = e.f_l = 0.0;
  for (const auto& c : e.conditions) {
    e.r_c += c.r_c, e.r_l += c.r_l, e.nrmse_c += c.nrmse_c, e.nrmse_l += c.nrmse_l, e.f_c += c.f_c, e.f_l += c.f_l;
  }
  const double n = std::max<double>(1.0, static_cast<double>(e.conditions.size()));
  e.r_c /= n, e.r_l /= n, e.nrmse_c /= n, e.nrmse_l /= n, e.f_c /= n, e.f_l /= n;
  e.index = index.value(e.r_c, e.r_l, e.nrmse_c, e.nrmse_l);
}

Evaluator::Evaluator(const Plan& plan, CurveModel& model, const Farm& farm, EvaluatorOptions opt)
    : plan_(&plan), model_(&model), farm_(&farm), opt_(std::move(opt)) {
  context_ = model.key() + "|config=" + (plan.quick ? "quick" : "paper") + "|params=";
  for (const auto& p : plan.params) context_ += p.name + ";";
  context_ += "|measured=";
  for (const auto& f : plan.measured_files) context_ += fs::weakly_canonical(f).string() + ";";
  context_ += "|conditions=";
  for (const auto& c : plan.conditions) context_ += c.label(true) + ";";
  const fs::path file = plan.output / "evaluations.json";
  if (opt_.resume && fs::exists(file)) {
    try {
      std::ifstream in(file);
      const json j = json::parse(in);
      if (j.at("context").get<std::string>() == context_) {
        for (const auto& e : j.at("evaluations")) {
          Evaluation ev;
          ev.x = e.at("x").get<std::vector<double>>();
          for (const auto& c : e.at("conditions")) ev.conditions.push_back(score_from(c));
          if (ev.x.size() != plan.params.size() || ev.conditions.size() != plan.conditions.size()) continue;
          finish_evaluation(ev, plan.index);
          known_[point_key(ev.x)] = ev;
        }
        if (opt_.progress && farm.rank() == 0)
          opt_.progress("resuming: " + std::to_string(known_.size()) + " evaluations from " + file.string());
      } else if (opt_.progress && farm.rank() == 0) {
        opt_.progress("note: " + file.string() + " belongs to another plan (model, data or parameters differ); "
                      "starting afresh");
      }
    } catch (const std::exception&) {
      if (opt_.progress && farm.rank() == 0) opt_.progress("note: " + file.string() + " is unreadable; starting afresh");
      known_.clear();
    }
  }
  // Every rank has read the file before rank 0 writes it again.
  farm.barrier();
}

std::vector<Evaluation> Evaluator::evaluate(const std::vector<Point>& points) {
  const std::size_t nc = plan_->conditions.size();
  // Points still to simulate (each distinct point once).
  std::vector<Point> todo;
  std::map<std::string, std::size_t> todo_index;
  for (const auto& p : points) {
    if (p.size() != plan_->params.size())
      throw std::logic_error("calibration: a point has " + std::to_string(p.size()) + " values for " +
                             std::to_string(plan_->params.size()) + " parameters");
    const std::string k = point_key(p);
    if (known_.count(k) || todo_index.count(k)) continue;
    todo_index[k] = todo.size();
    todo.push_back(p);
  }
  if (!todo.empty()) {
    const std::size_t njobs = todo.size() * nc;
    std::vector<CurveModel::Job> mine;
    std::vector<std::size_t> mine_index;
    for (const std::size_t k : farm_->mine(njobs)) {
      CurveModel::Job j;
      const Point& p = todo[k / nc];
      for (std::size_t i = 0; i < p.size(); ++i) j.params[plan_->params[i].name] = p[i];
      j.condition = plan_->conditions[k % nc];
      mine.push_back(std::move(j));
      mine_index.push_back(k);
    }
    std::vector<double> buf(njobs * kScoreFields, 0.0);
    std::exception_ptr error;
    try {
      const auto recs = mine.empty() ? std::vector<analysis::Recording>{} : model_->run(mine);
      for (std::size_t q = 0; q < mine.size(); ++q) {
        std::vector<const analysis::Recording*> meas;
        for (const auto& m : plan_->measured)
          if (m.condition == mine[q].condition) meas.push_back(&m);
        pack(score_job(recs.at(q), meas), &buf[mine_index[q] * kScoreFields]);
      }
    } catch (...) {
      error = std::current_exception();
    }
    if (farm_->failures(static_cast<bool>(error)) > 0) {
      if (error) std::rethrow_exception(error);
      throw StageError("calibrate", "a simulation failed on another MPI rank (its message is on that rank's output)");
    }
    farm_->sum(buf);
    for (std::size_t i = 0; i < todo.size(); ++i) {
      Evaluation e;
      e.x = todo[i];
      for (std::size_t c = 0; c < nc; ++c) e.conditions.push_back(unpack(&buf[(i * nc + c) * kScoreFields]));
      finish_evaluation(e, plan_->index);
      known_[point_key(e.x)] = e;
    }
  }
  std::vector<Evaluation> out;
  bool fresh = !todo.empty();
  for (const auto& p : points) {
    const std::string k = point_key(p);
    const Evaluation& e = known_.at(k);
    if (!asked_.count(k)) {
      asked_[k] = true;
      order_.push_back(e);
      if (!todo_index.count(k)) ++reused_;
      if (opt_.progress && farm_->rank() == 0) {
        char b[160];
        std::snprintf(b, sizeof b, "evaluation %zu%s: index %.4f (R_C %.4f, R_L %.4f, NRMSE_C %.4f, NRMSE_L %.4f)",
                      order_.size(), todo_index.count(k) ? "" : " (from the evaluations file)", e.index, e.r_c, e.r_l,
                      e.nrmse_c, e.nrmse_l);
        opt_.progress(b);
      }
    }
    out.push_back(e);
  }
  if (fresh) save();
  return out;
}

void Evaluator::save() const {
  if (farm_->rank() != 0) return;
  json ev = json::array();
  // Everything known, in key order: a resumed run keeps the evaluations of the interrupted one.
  for (const auto& [k, e] : known_) {
    json c = json::array();
    for (const auto& s : e.conditions) c.push_back(score_json(s));
    ev.push_back({{"x", e.x}, {"conditions", c}});
  }
  fs::create_directories(plan_->output);
  write_text_atomically(plan_->output / "evaluations.json",
                        json{{"context", context_}, {"evaluations", ev}}.dump(1) + "\n");
}

}  // namespace plantdem::calibration
