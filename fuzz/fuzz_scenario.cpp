// Fuzz target: a DEM scenario (TOML), as `run` reads it, parsed and checked (not run).
#include "fuzz/fuzz_target.hpp"
#include "solver/scenario/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace plantdem;
  const std::string text(reinterpret_cast<const char*>(data), size);
  return fuzz::expect_clean_failure([&] { scenario::parse_scenario_text(text, "fuzz-scenario.toml"); });
}
