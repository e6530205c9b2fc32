// The plantdem command: one executable, one verb per job. Each verb lives in its own cmd_*.cpp
// and is listed once in tools/commands.hpp; bad input ends in one line and exit 2.
#include <CLI/CLI.hpp>
#include <iostream>

#include "plantdem/version.hpp"
#include "solver/error.hpp"
#include "tools/commands.hpp"

int main(int argc, char** argv) {
  CLI::App app{"plantdem: 3D plant scans to validated DEM models"};
  app.set_version_flag("--version", plantdem::kVersion);
  app.require_subcommand(1);
  for (const auto& reg : plantdem::tools::command_table()) reg(app);
  // Each verb runs from its subcommand's callback, inside parse().
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const plantdem::InputError& e) {
    std::cerr << "plantdem: error: " << e.what() << "\n";
    return 2;
  } catch (const plantdem::StageError& e) {
    std::cerr << "plantdem: error: " << e.what() << "\n";
    return 3;
  } catch (const std::exception& e) {
    std::cerr << "plantdem: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
