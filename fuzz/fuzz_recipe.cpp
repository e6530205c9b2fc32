// Fuzz target: a plant recipe (TOML), as `build` reads it, and a model library plan, as `library` does.
// A text with a [vary] table goes to the library reader, any other to the recipe reader, so one corpus
// serves both.
#include <string>

#include "builder/recipe.hpp"
#include "fuzz/fuzz_target.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace plantdem;
  const bool library = std::string(reinterpret_cast<const char*>(data), size).find("[vary]") != std::string::npos;
  const auto file = fuzz::as_file(data, size, "toml");
  return fuzz::expect_clean_failure([&] {
    if (library)
      builder::parse_library(file);
    else
      builder::parse_recipe(file);
  });
}
