#pragma once
// What every libFuzzer harness shares: the input written to a file (the readers take paths, as the CLI
// gives them), and the rule that a reader may only fail with eigengrasp::Error. Anything else escaping
// (std::bad_alloc, a YAML or JSON library exception, std::out_of_range) is a bug, and libFuzzer reports
// it as a crash, as it does ASan's and UBSan's findings.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include "eigengrasp/core/error.hpp"

namespace eigengrasp::fuzz {

/// A folder of this process's own, made once.
inline const std::filesystem::path& workDir() {
  static const std::filesystem::path dir = [] {
    const auto d = std::filesystem::temp_directory_path() / ("eigengrasp_fuzz_" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

/// The shipped datasets (for the readers whose files name others: a hand's URDF, an arm's hand).
inline std::filesystem::path datasets() { return EIGENGRASP_DATASETS_DIR; }

/// Writes the input to `name` in the work folder (or in `dir`) and returns its path.
inline std::filesystem::path inputFile(const std::uint8_t* data, std::size_t size, const std::string& name,
                                       const std::filesystem::path& dir = workDir()) {
  const auto p = dir / name;
  std::ofstream(p, std::ios::binary | std::ios::trunc).write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  return p;
}

/// Runs a reader: its Error is an answer (bad input, refused); every other exception goes on to libFuzzer.
template <class F>
void read(F&& f) {
  try {
    f();
  } catch (const Error&) {
  }
}

}  // namespace eigengrasp::fuzz
