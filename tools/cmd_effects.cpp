// `plantdem effects [--json F]`: the effects library (effects/effect_table.hpp), every candidate effect
// with its formula's source and its parameters (unit, default, range), so scripts can drive
// diagnose / add-effect / synth-bench.
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "effects/effect_table.hpp"
#include "effects/effects_json.hpp"
#include "solver/atomic_file.hpp"
#include "solver/output_paths.hpp"
#include "tools/commands.hpp"

namespace plantdem::tools {

namespace {

struct Args {
  std::string json_path;
};

void run(const Args& a) {
  check_outputs({}, {{"--json", a.json_path}});
  for (const auto& e : effects::effect_table()) {
    std::cout << e.name << ": " << e.summary << "\n  source: " << e.reference << "\n";
    std::cout << "  parameter            unit          default        min            max\n";
    for (const auto& p : e.params) {
      char line[256];
      std::snprintf(line, sizeof line, "  %-20s %-13s %-14.6g %-14.6g %.6g\n", std::string(p.name).c_str(),
                    std::string(p.unit).c_str(), p.default_value, p.min, p.max);
      std::cout << line;
    }
    std::cout << "\n";
  }
  std::cout << effects::effect_table().size() << " effects, all off by default\n";
  if (!a.json_path.empty()) write_text_atomically(a.json_path, effects::effects_json().dump(2) + "\n");
}

}  // namespace

void register_effects(CLI::App& app) {
  auto args = std::make_shared<Args>();
  CLI::App* c = app.add_subcommand(
      "effects", "List the effects library: candidate physical effects, their sources and parameters");
  c->add_option("--json", args->json_path, "Write the effects and their parameters (unit, default, range) as JSON");
  c->callback([args] { run(*args); });
}

}  // namespace plantdem::tools
