// Writes SYNTHETIC bench CSVs of the calibration's closed-form surrogate (calibration/surrogate.hpp) for
// bench/calibrate_methods.sh: `plantdem_surrogate_curves DIR SPEED...` writes DIR/bench_SPEED.csv at each
// pull speed (m/s) from the paper's calibrated set X1-X5.
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <string>

#include "calibration/surrogate.hpp"

int main(int argc, char** argv) {
  if (argc < 3) {
    std::cerr << "usage: plantdem_surrogate_curves DIR SPEED...\n";
    return 2;
  }
  const std::filesystem::path dir = argv[1];
  std::filesystem::create_directories(dir);
  std::map<std::string, double> truth;
  for (const auto& p : plantdem::calibration::surrogate_params()) truth[p.name] = p.value;
  for (int i = 2; i < argc; ++i) {
    const double v = std::atof(argv[i]);
    if (!(v > 0.0)) {
      std::cerr << "plantdem_surrogate_curves: speed '" << argv[i] << "' is not a positive number (m/s)\n";
      return 2;
    }
    const auto f = dir / ("bench_" + std::string(argv[i]) + ".csv");
    plantdem::calibration::write_surrogate_bench(truth, v, f);
    std::cout << f.string() << "\n";
  }
  return 0;
}
