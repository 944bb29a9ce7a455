#pragma once
/// Subcommand registry of the `lctrack` executable. Each apps/cmd_*.cpp adds
/// one subcommand with LCTRACK_REGISTER_COMMAND; main.cpp only parses,
/// dispatches and maps exceptions to the exit codes of the contract:
/// 0 success, 1 anything else, 2 bad usage or input, 3 `eval --gate` missed.
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace lct::app {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;
inline constexpr int kExitBadInput = 2;
inline constexpr int kExitGateMissed = 3;

/// Adds a subcommand to `app`. The returned function runs it after parsing
/// and returns its exit code; it throws lct::InputError for bad input.
using CommandSetup = std::function<std::function<int()>(CLI::App& app)>;

struct CommandEntry {
  std::string name;
  CommandSetup setup;
};

/// The registered commands, in registration order.
std::vector<CommandEntry>& command_registry();

struct CommandRegistrar {
  CommandRegistrar(std::string name, CommandSetup setup) {
    command_registry().push_back({std::move(name), std::move(setup)});
  }
};

}  // namespace lct::app

#define LCTRACK_CONCAT_INNER(a, b) a##b
#define LCTRACK_CONCAT(a, b) LCTRACK_CONCAT_INNER(a, b)
/// Registers a subcommand: LCTRACK_REGISTER_COMMAND("dof", setup_dof_command);
#define LCTRACK_REGISTER_COMMAND(name, setup) \
  static ::lct::app::CommandRegistrar LCTRACK_CONCAT(lctrack_registrar_, __LINE__)(name, setup)
