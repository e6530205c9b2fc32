#pragma once
// The verb table: adding a verb is one cmd_*.cpp file and one row here.
#include <CLI/CLI.hpp>
#include <functional>
#include <vector>

namespace plantdem::tools {

void register_mesh_to_model(CLI::App& app);
void register_synth_scan(CLI::App& app);
void register_run(CLI::App& app);
void register_calibrate(CLI::App& app);
void register_modulus(CLI::App& app);
void register_build(CLI::App& app);
void register_bend(CLI::App& app);
void register_library(CLI::App& app);
void register_compare(CLI::App& app);
void register_pull(CLI::App& app);
void register_effects(CLI::App& app);
void register_synth_bench(CLI::App& app);
void register_diagnose(CLI::App& app);
void register_add_effect(CLI::App& app);
void register_history(CLI::App& app);

inline const std::vector<std::function<void(CLI::App&)>>& command_table() {
  static const std::vector<std::function<void(CLI::App&)>> table = {
      register_mesh_to_model,
      register_synth_scan,
      register_run,
      register_calibrate,
      register_modulus,
      register_build,
      register_bend,
      register_library,
      register_compare,
      register_pull,
      register_effects,
      register_synth_bench,
      register_diagnose,
      register_add_effect,
      register_history,
  };
  return table;
}

}  // namespace plantdem::tools
