// The plantdem command: one executable, one verb per job. Each verb lives in its own cmd_*.cpp
// and is listed once in tools/commands.hpp.
//
// Every failure ends in one line on stderr and a documented exit code: 2 for input the user can correct
// (a bad file, option or path, a command line CLI11 refuses), 3 when a stage could not reach its
// guarantee or the machine ran out of something (memory). An error of a library underneath (the file
// system, JSON) is said in the project's words with the path or the cause it names, never as raw text.
#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <new>
#include <nlohmann/json.hpp>
#include <string>

#include "plantdem/version.hpp"
#include "solver/error.hpp"
#include "tools/commands.hpp"

namespace {

/// `text` on one line: line breaks become "; ".
std::string one_line(std::string text) {
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  std::string out;
  for (char c : text) {
    if (c == '\n')
      out += "; ";
    else if (c != '\r')
      out += c;
  }
  return out;
}

int fail(const std::string& message, int code) {
  std::cerr << "plantdem: error: " << one_line(message) << "\n";
  return code;
}

/// The verb the command line named ("pull"), or "" before one was recognised.
std::string verb_of(const CLI::App& app) {
  for (const CLI::App* sub : app.get_subcommands()) return sub->get_name();
  return "";
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"plantdem: 3D plant scans to validated DEM models"};
  app.set_version_flag("--version", plantdem::kVersion);
  app.require_subcommand(1);
  for (const auto& reg : plantdem::tools::command_table()) reg(app);
  if (argc > 1 && argv[1][0] != '-') {
    bool known = false;
    std::string verbs;
    for (const CLI::App* sub : app.get_subcommands({})) {
      known = known || sub->get_name() == argv[1];
      verbs += (verbs.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) return fail(std::string("unknown verb '") + argv[1] + "'; the verbs are " + verbs, 2);
  }
  // Each verb runs from its subcommand's callback, inside parse().
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (e.get_exit_code() == 0) return app.exit(e);  // --help, --version
    const std::string verb = verb_of(app);
    return fail(std::string(e.what()) + "; run `plantdem " + (verb.empty() ? "" : verb + " ") + "--help`", 2);
  } catch (const plantdem::InputError& e) {
    return fail(e.what(), 2);
  } catch (const plantdem::StageError& e) {
    return fail(e.what(), 3);
  } catch (const std::filesystem::filesystem_error& e) {
    const std::string path = e.path1().empty() ? std::string("a path") : e.path1().string();
    return fail(path + ": " + e.code().message() + "; check that the path exists and its folder is writable", 2);
  } catch (const nlohmann::json::exception& e) {
    return fail(std::string("a JSON file is malformed or lacks a field (") + e.what() +
                    "); rewrite it with the plantdem verb that makes it",
                2);
  } catch (const std::bad_alloc&) {
    return fail("out of memory; use a smaller input or configuration, or a machine with more memory", 3);
  } catch (const std::exception& e) {
    return fail(std::string("internal error: ") + e.what() + "; this is a fault of plantdem, please report it", 3);
  }
  return 0;
}
