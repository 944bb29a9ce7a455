#pragma once
/// Shared by the libFuzzer harnesses (tests/fuzz, -DLCTRACK_FUZZ=ON): the
/// loaders read files, so each input is written to a file in a folder of
/// this process and loaded from there, as the tools load it.
///
/// The contract under test: bad input throws lct::InputError, or
/// std::invalid_argument from core's validation (both exit 2 in the tools,
/// apps/main.cpp). Any other exception escapes the harness, and libFuzzer
/// reports it as a crash; so do a signal, a sanitizer finding, a hang
/// (-timeout) and memory beyond -rss_limit_mb.
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

#include "core/error.hpp"

namespace lct::fuzz {

/// This process's scratch folder, made on first use and removed at exit.
inline const std::filesystem::path& scratch() {
  static const std::filesystem::path dir = [] {
    const char* base = std::getenv("TMPDIR");
    std::filesystem::path d = std::filesystem::path(base && *base ? base : "/tmp") /
                              ("lctrack-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    std::atexit([] {
      std::error_code ec;
      std::filesystem::remove_all(scratch(), ec);
    });
    return d;
  }();
  return dir;
}

/// Writes the input to scratch()/name and returns the path.
inline std::filesystem::path write_input(const std::string& name, const std::uint8_t* data, std::size_t size) {
  const std::filesystem::path p = scratch() / name;
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) std::abort();  // the harness's own failure, not the loader's
  return p;
}

/// Runs a load; exit 2's exceptions are the expected answer to bad input.
template <class F>
void expect_input_error_or_success(F&& load) {
  try {
    load();
  } catch (const std::invalid_argument&) {  // lct::InputError and core validation
  }
}

}  // namespace lct::fuzz
