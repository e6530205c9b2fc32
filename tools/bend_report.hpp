#pragma once
// The JSON and CSV forms of a virtual three-point bending test (builder/bend_test.hpp), and the
// --target-modulus option, shared by `plantdem bend` and `plantdem build --target-modulus`.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "builder/bend_test.hpp"

namespace plantdem::tools {

/// Every number of the test with its unit in the key; the curve as columns when `with_curve`.
nlohmann::json bend_report_json(const builder::BendSetup& setup, const builder::BendOptions& options,
                                const builder::BendResult& result, bool with_curve);

/// The loading branch the fit used as CSV (time_s, nose_travel_mm, deflection_mm, force_N, ...), readable
/// by `plantdem modulus`, which then finds the same modulus.
void write_bend_curve_csv(const std::filesystem::path& file, const builder::BendSetup& setup,
                          const builder::BendResult& result);

/// Refuses a --target-modulus that is not a positive modulus (InputError, `fix` as the example).
void check_target_modulus(double target, const std::string& fix);

/// The test's target: the modulus given by --target-modulus (checked with check_target_modulus).
void set_target_modulus(builder::BendSetup& setup, double target);

}  // namespace plantdem::tools
