#pragma once
// What every fuzz target shares: the input written to a file of its own (the readers take paths, as a
// user's command does), and the one rule a reader must keep: bad bytes end in InputError or StageError
// (the command prints those as one line and exits 2 or 3). Any other exception is a finding: it would
// reach the user as library text. A crash, a sanitizer report or a hang is a finding too (libFuzzer
// reports those itself; the replay driver runs under a ctest timeout).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "solver/error.hpp"

namespace plantdem::fuzz {

/// `size` bytes of `data` as the file ".../input.EXT" in a folder of this process's own.
inline std::filesystem::path as_file(const std::uint8_t* data, std::size_t size, const std::string& ext) {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("plantdem-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  const auto file = dir / ("input." + ext);
  std::ofstream(file, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data),
                                                               static_cast<std::streamsize>(size));
  return file;
}

/// Runs `read`; the errors a user is meant to see pass, anything else aborts with its text.
template <class F>
int expect_clean_failure(F&& read) {
  try {
    read();
  } catch (const InputError&) {
  } catch (const StageError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: an internal error reached the user: %s\n", e.what());
    std::abort();
  }
  return 0;
}

}  // namespace plantdem::fuzz
