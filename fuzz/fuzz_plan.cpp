// Fuzz target: a calibration plan (TOML), as `calibrate` reads it, against the closed-form surrogate's
// parameter catalogue (the plan's own measured files are then missing, which must be an InputError too).
#include "calibration/plan.hpp"
#include "calibration/surrogate.hpp"
#include "fuzz/fuzz_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace plantdem;
  static const auto catalogue = calibration::surrogate_params();
  const auto file = fuzz::as_file(data, size, "toml");
  return fuzz::expect_clean_failure([&] { calibration::load_plan(file, catalogue); });
}
