// measurement_chain in a pull: the recorded F_L1, F_L2 and F_C pass through the platform resonance, the
// load-cell low-pass and the zero drift (effects/measurement_chain.hpp). A sensor effect: the physics is
// untouched, only what the load cells record changes.
//
// Rationale.
// - The chain is causal, so the recorded value of a sample depends on the raw samples up to it only.
//   Each sample is recorded as it is taken (the run file's sensor rows, the peak, the CSV all see the
//   recorded series) as the last value of apply_measurement_chain over the raw series so far: the
//   recorded series is then exactly apply_measurement_chain of the whole raw series, with no second
//   implementation of the filters. Cost: O(n) per sample, ~1e7 operations for a 3 s pull at 1 kHz.
// - The raw series so far is hook state (checkpointed). Samples are uniform at the pull's
//   sample_interval from t = 0 (the first, unaveraged sample), the series' dt.
#include <string>

#include "effects/measurement_chain.hpp"
#include "pull/hooks/hook_io.hpp"
#include "pull/hooks/hook_table.hpp"

namespace plantdem::pull {

namespace {

effects::MeasurementChainParams params(const EffectValues& v) {
  effects::MeasurementChainParams p;
  p.cutoff = v.at("cutoff");
  p.natural_frequency = v.at("natural_frequency");
  p.damping_ratio = v.at("damping_ratio");
  p.drift = v.at("drift");
  return p;
}

class MeasurementChainHook : public EffectHook {
 public:
  MeasurementChainHook(const EffectValues& v, const HookSite& site) : p_(params(v)), dt_(site.sample_interval) {}

  void on_sample(ForceReading& r) override {
    raw_[0].push_back(r.f_l1);
    raw_[1].push_back(r.f_l2);
    raw_[2].push_back(r.f_c);
    r.f_l1 = effects::apply_measurement_chain(p_, raw_[0], dt_).back();
    r.f_l2 = effects::apply_measurement_chain(p_, raw_[1], dt_).back();
    r.f_c = effects::apply_measurement_chain(p_, raw_[2], dt_).back();
  }

  void save_state(std::ostream& out) const override {
    support::BinaryWriter w(out);
    for (const auto& s : raw_) w.vec(s);
  }
  void load_state(std::istream& in, const std::string& where) override {
    auto rd = hook_io::reader(in, where);
    for (auto& s : raw_) hook_io::get_vec(rd, s, where);
  }

 private:
  effects::MeasurementChainParams p_;
  double dt_ = 0.0;
  std::vector<double> raw_[3];
};

}  // namespace

void check_measurement_chain(const EffectValues& v, double sample_interval, const std::string& where) {
  const double nyquist = 0.5 / sample_interval;
  if (!(v.at("natural_frequency") < nyquist))
    throw InputError(where, "measurement_chain.natural_frequency = " + std::to_string(v.at("natural_frequency")) +
                     " Hz is not below the Nyquist frequency " + std::to_string(nyquist) + " Hz of the sampling",
                     "give a lower natural_frequency or sample faster (--sample-rate)");
}

std::unique_ptr<EffectHook> make_measurement_chain_hook(const EffectValues& v, const HookSite& site, const dem::World&) {
  if (!(site.sample_interval > 0.0))
    throw InputError("measurement_chain", "the pull has no sample interval", "give a positive --sample-rate");
  return std::make_unique<MeasurementChainHook>(v, site);
}

}  // namespace plantdem::pull
