#pragma once
// The JSON and CSV forms of a virtual three-point bending test (builder/bend_test.hpp), shared by
// `plantdem bend` and `plantdem build --target-modulus`.
#include <filesystem>
#include <nlohmann/json.hpp>

#include "builder/bend_test.hpp"

namespace plantdem::tools {

/// Every number of the test with its unit in the key; the curve as columns when `with_curve`.
nlohmann::json bend_report_json(const builder::BendSetup& setup, const builder::BendOptions& options,
                                const builder::BendResult& result, bool with_curve);

/// The loading branch the fit used as CSV (time_s, nose_travel_mm, deflection_mm, force_N, ...), readable
/// by `plantdem modulus`, which then finds the same modulus.
void write_bend_curve_csv(const std::filesystem::path& file, const builder::BendSetup& setup,
                          const builder::BendResult& result);

}  // namespace plantdem::tools
