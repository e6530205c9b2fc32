// The fuzz targets without libFuzzer: each argument is a file, or a folder whose files are each one
// input, fed to LLVMFuzzerTestOneInput in name order. This is how CI runs the regression corpus with the
// project's ordinary compiler; bench/fuzz.sh builds the same targets with clang's libFuzzer instead.
// Exit 0 when every input was fed (a finding aborts), 2 for a missing argument, 1 when there was none.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

int main(int argc, char** argv) {
  namespace fs = std::filesystem;
  std::vector<fs::path> files;
  for (int i = 1; i < argc; ++i) {
    // "?FOLDER": optional (data a user's clone does not have); said and passed over when absent.
    const bool optional = argv[i][0] == '?';
    const fs::path p = optional ? argv[i] + 1 : argv[i];
    if (optional && !fs::exists(p)) {
      std::printf("skipped: %s is absent\n", p.string().c_str());
      continue;
    }
    if (fs::is_directory(p)) {
      for (const auto& e : fs::directory_iterator(p))
        if (e.is_regular_file() && e.path().filename() != "README.md") files.push_back(e.path());
    } else if (fs::is_regular_file(p)) {
      files.push_back(p);
    } else {
      std::fprintf(stderr, "replay: %s: no such file or folder\n", argv[i]);
      return 2;
    }
  }
  std::sort(files.begin(), files.end());
  for (const auto& f : files) {
    std::ifstream in(f, std::ios::binary);
    const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::fprintf(stderr, "replay: %s (%zu bytes)\n", f.string().c_str(), bytes.size());
    LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
  }
  std::printf("replayed %zu inputs\n", files.size());
  return files.empty() ? 1 : 0;
}
