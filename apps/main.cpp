/// `lctrack`: the command line. Thin: parse, call, report.
#include <algorithm>
#include <exception>
#include <iostream>
#include <map>

#include "apps/commands.hpp"
#include "core/error.hpp"
#include "lctrack/version.hpp"

namespace lct::app {
std::vector<CommandEntry>& command_registry() {
  static std::vector<CommandEntry> registry;
  return registry;
}
}  // namespace lct::app

int main(int argc, char** argv) {
  using namespace lct::app;
  CLI::App app{
      "lctrack: model and track line-constrained mechanical systems (pistons, "
      "pantographs, closed chains) from stereo images",
      "lctrack"};
  app.set_version_flag("--version", std::string("lctrack ") + lct::kVersion);
  app.require_subcommand(1);
  app.fallthrough(false);

  auto& entries = command_registry();
  std::map<std::string, std::function<int()>> runners;
  for (auto& entry : entries) {
    runners[entry.name] = entry.setup(app);
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    // CLI11's own codes (106, 109, ...) are mapped to the contract's 2.
    app.exit(e);
    return kExitBadInput;
  }

  for (CLI::App* sub : app.get_subcommands()) {
    auto it = runners.find(sub->get_name());
    if (it == runners.end()) continue;
    try {
      return it->second();
    } catch (const std::invalid_argument& e) {  // lct::InputError and core validation
      std::cerr << "lctrack " << sub->get_name() << ": error: " << e.what() << "\n";
      return kExitBadInput;
    } catch (const std::logic_error& e) {  // a broken invariant: a bug, not bad input
      std::cerr << "lctrack " << sub->get_name() << ": internal error: " << e.what()
                << " (please report it with the command line)\n";
      return kExitFailure;
    } catch (const std::exception& e) {
      std::cerr << "lctrack " << sub->get_name() << ": failed: " << e.what() << "\n";
      return kExitFailure;
    }
  }
  return kExitFailure;
}
