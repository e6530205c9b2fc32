// Fuzz target: a measured bench curve (CSV with `# key = value` conditions), as `compare`, `diagnose` and
// `calibrate` read it: the table, then the recording with its units and conditions checked.
#include "analysis/compare.hpp"
#include "analysis/csv_table.hpp"
#include "fuzz/fuzz_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace plantdem;
  const auto file = fuzz::as_file(data, size, "csv");
  return fuzz::expect_clean_failure([&] {
    analysis::read_csv_table(file);
    analysis::load_recording(file, "measured");
  });
}
