// `plantdem synth-scan`: writes a SYNTHETIC corm scan (noise, holes, spikes, islands, duplicate and
// flipped faces, non-manifold fins) and its `<file>.truth.json` (true volume and dimensions of the clean
// surface). The project has no real taro scan; these stand in for one in tests and examples.
#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "solver/error.hpp"
#include "solver/output_paths.hpp"
#include "synthetic/synth_scan.hpp"
#include "tools/commands.hpp"

namespace plantdem::tools {

namespace {

using synthetic::SynthScan;
using synthetic::SynthScanOptions;

struct SynthScanArgs {
  std::string output;
  std::string dims;    // "L,W,H" in mm, empty: from the preset
  std::string preset;  // empty: mother
  SynthScanOptions opt;
};

/// "L,W,H" -> mm; anything else is an InputError on --dims.
Eigen::Vector3d parse_dims(const std::string& text) {
  std::vector<std::string> items;
  std::istringstream in(text);
  for (std::string item; std::getline(in, item, ',');) items.push_back(item);
  if (items.size() != 3 || text.back() == ',')
    throw InputError("--dims", "expected three comma-separated lengths, got '" + text + "'",
                     "pass L,W,H in mm, e.g. --dims 64.46,64.26,83.01");
  Eigen::Vector3d d;
  for (int k = 0; k < 3; ++k) {
    const std::string& item = items[static_cast<std::size_t>(k)];
    char* end = nullptr;
    d[k] = std::strtod(item.c_str(), &end);
    if (end == item.c_str() || *end != '\0')
      throw InputError("--dims", "'" + item + "' is not a number", "pass three lengths in mm: L,W,H");
  }
  return d;
}

void run(const SynthScanArgs& args) {
  SynthScanOptions opt = args.opt;
  if (!args.dims.empty() && !args.preset.empty())
    throw InputError("--dims", "given together with --preset", "pass one of them");
  if (!args.dims.empty()) {
    opt.dims_mm = parse_dims(args.dims);
  } else {
    opt.dims_mm = synthetic::corm_preset_dims_mm(args.preset.empty() ? "mother" : args.preset);
  }
  // Both files (the scan and its truth beside it) must be writable before the scan is made.
  check_outputs({}, {{"-o", args.output}, {"-o (its truth file)", args.output + ".truth.json"}});
  const SynthScan scan = synthetic::make_synthetic_corm(opt);
  synthetic::write_synthetic_scan(args.output, scan, opt);
  const bool points = std::filesystem::path(args.output).extension() == ".xyz";
  char line[512];
  std::snprintf(line, sizeof line,
                "SYNTHETIC scan %s: %ld %s; truth %.2f x %.2f x %.2f mm, %.1f mm^3 (in %s.truth.json)\n",
                args.output.c_str(), static_cast<long>(points ? scan.mesh.V.rows() : scan.mesh.F.rows()),
                points ? "points" : "faces", scan.true_dims_mm.x(), scan.true_dims_mm.y(), scan.true_dims_mm.z(),
                scan.true_volume_mm3, args.output.c_str());
  std::cout << line;
}

}  // namespace

void register_synth_scan(CLI::App& app) {
  auto args = std::make_shared<SynthScanArgs>();
  SynthScanOptions& o = args->opt;
  CLI::App* sub = app.add_subcommand(
      "synth-scan",
      "Write a SYNTHETIC corm scan with scanner artefacts (.stl .ply .obj .off, or .xyz points) and its "
      "<file>.truth.json (true volume and dimensions)");
  sub->add_option("-o,--output", args->output, "Scan to write; the format follows the extension")->required();
  sub->add_option("--dims", args->dims, "Length,width,height in mm, length >= width, height largest");
  sub->add_option("--preset", args->preset,
                  "Paper's corm size: mother (64.46 x 64.26 x 83.01), sister1 (32.06 x 29.01 x 40.85), "
                  "sister2 (27.44 x 25.62 x 31.74); default mother");
  sub->add_option("--seed", o.seed, "Seed of every random artefact")->capture_default_str();
  sub->add_option("--resolution", o.resolution, "Edges along a half great circle (faces ~ 3 res^2)")
      ->capture_default_str();
  sub->add_option("--lobes", o.lobe_amplitude, "Relative amplitude of the lobes and bumps")->capture_default_str();
  sub->add_option("--top-flattening", o.top_flattening, "0 = round top; larger = squarer top")
      ->capture_default_str();
  sub->add_option("--taper", o.taper, "Relative narrowing of the section towards the top")->capture_default_str();
  sub->add_option("--noise", o.noise_mm, "Standard deviation of the noise along the normals, mm")
      ->capture_default_str();
  sub->add_option("--holes", o.holes, "Patches of faces removed")->capture_default_str();
  sub->add_option("--hole-size", o.hole_radius, "Radius of each hole as a fraction of the mean dimension")
      ->capture_default_str();
  sub->add_option("--spikes", o.spikes, "Vertices pulled far out along the normal (the 'nail')")
      ->capture_default_str();
  sub->add_option("--islands", o.islands, "Disconnected pieces: scanner table, debris")->capture_default_str();
  sub->add_option("--duplicates", o.duplicate_faces, "Faces written twice")->capture_default_str();
  sub->add_option("--flipped", o.flipped_faces, "Faces with reversed orientation")->capture_default_str();
  sub->add_option("--non-manifold", o.non_manifold_edges, "Fins glued onto an existing edge")
      ->capture_default_str();
  sub->add_flag("--ascii", o.ascii_stl, "Write .stl as ascii instead of binary");
  sub->callback([args] { run(*args); });
}

}  // namespace plantdem::tools
