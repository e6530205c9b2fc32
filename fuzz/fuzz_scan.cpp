// Fuzz target: a scan as a user hands it to mesh-to-model, through the importer and, for a surface of
// modest size, the cleaner. The format is sniffed from the bytes (the importer itself goes by the file
// name's extension), so one corpus holds every format.
#include <cstring>

#include "builder/clean.hpp"
#include "builder/scan_io.hpp"
#include "fuzz/fuzz_target.hpp"

namespace {

std::string sniff_extension(const std::uint8_t* data, std::size_t size) {
  auto starts = [&](const char* s) { return size >= std::strlen(s) && std::memcmp(data, s, std::strlen(s)) == 0; };
  if (starts("ply")) return "ply";
  if (starts("OFF") || starts("COFF") || starts("NOFF")) return "off";
  if (starts("solid")) return "stl";
  if (size >= 84) {
    std::uint32_t n = 0;
    std::memcpy(&n, data + 80, 4);
    if (84 + 50ull * n == size) return "stl";
  }
  for (std::size_t i = 0; i + 1 < size && i < 4096; ++i)
    if ((i == 0 || data[i - 1] == '\n') && (data[i] == 'v' || data[i] == 'f') && data[i + 1] == ' ') return "obj";
  return "xyz";
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace plantdem;
  const auto file = fuzz::as_file(data, size, sniff_extension(data, size));
  return fuzz::expect_clean_failure([&] {
    std::string warning;
    const auto scan = builder::import_scan(file, builder::LengthUnit::mm, /*unit_given=*/true, &warning);
    if (scan.mesh.is_point_cloud() || scan.mesh.F.rows() > 20000) return;  // a cloud, or too slow to fuzz
    builder::CleanOptions opt;
    builder::CleanReport report;
    builder::clean_mesh(scan.mesh, opt, report);
  });
}
