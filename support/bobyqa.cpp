#include "support/bobyqa.hpp"

#include <nlopt.h>

#include <cmath>
#include <exception>
#include <stdexcept>

namespace plantdem::support {

namespace {

struct Context {
  const std::function<double(const std::vector<double>&)>* f = nullptr;
  nlopt_opt opt = nullptr;
  bool maximise = false;
  std::exception_ptr error;
};

/// The objective as NLopt calls it; after a throw, the worst value until NLopt has stopped.
double objective(unsigned n, const double* x, double* grad, void* data) {
  (void)grad;  // derivative-free
  auto* c = static_cast<Context*>(data);
  const double worst = c->maximise ? -HUGE_VAL : HUGE_VAL;
  if (c->error) return worst;
  try {
    return (*c->f)(std::vector<double>(x, x + n));
  } catch (...) {
    c->error = std::current_exception();
    nlopt_force_stop(c->opt);
    return worst;
  }
}

}  // namespace

BobyqaResult bobyqa(const std::function<double(const std::vector<double>&)>& f, std::vector<double> start,
                    const BobyqaSettings& s) {
  const auto n = static_cast<unsigned>(start.size());
  const bool cobyla = s.cobyla_for_one && n < 2;
  nlopt_opt opt = nlopt_create(cobyla ? NLOPT_LN_COBYLA : NLOPT_LN_BOBYQA, n);
  if (!opt) throw std::runtime_error("NLopt could not create the optimizer");
  struct Guard {
    nlopt_opt o;
    ~Guard() { nlopt_destroy(o); }
  } guard{opt};
  Context ctx{&f, opt, s.maximise, {}};
  nlopt_set_lower_bounds(opt, s.lower.data());
  nlopt_set_upper_bounds(opt, s.upper.data());
  if (s.maximise)
    nlopt_set_max_objective(opt, objective, &ctx);
  else
    nlopt_set_min_objective(opt, objective, &ctx);
  nlopt_set_maxeval(opt, s.max_evaluations);
  nlopt_set_xtol_abs1(opt, s.xtol_abs);
  nlopt_set_initial_step(opt, s.initial_step.data());
  BobyqaResult r;
  const nlopt_result rc = nlopt_optimize(opt, start.data(), &r.value);
  if (ctx.error) std::rethrow_exception(ctx.error);
  r.x = std::move(start);
  r.stop = static_cast<BobyqaStop>(rc);
  r.stop_text = nlopt_result_to_string(rc);
  r.algorithm = cobyla ? "LN_COBYLA" : "LN_BOBYQA";
  return r;
}

}  // namespace plantdem::support
