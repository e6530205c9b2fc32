// Fuzz target: the error ledger (JSON) that add-effect appends to and history reads.
#include "diagnosis/ledger.hpp"
#include "fuzz/fuzz_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace plantdem;
  const auto file = fuzz::as_file(data, size, "json");
  return fuzz::expect_clean_failure([&] { diagnosis::read_ledger(file); });
}
