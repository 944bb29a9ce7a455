/// `lctrack import-urdf ROBOT.urdf --out FILE [--extras FILE]
/// [--package NAME=DIR]...`: a URDF robot description as a mechanism file
/// (scenarios/urdf_import.hpp), its joined meshes in "<out stem>_meshes/".
#include <cstdlib>
#include <iostream>
#include <memory>

#include "apps/commands.hpp"
#include "core/error.hpp"
#include "scenarios/io_util.hpp"
#include "scenarios/urdf_import.hpp"

namespace lct::app {
namespace {

struct ImportUrdfArgs {
  std::string urdf;
  std::string out;
  std::string extras;
  std::vector<std::string> packages;
};

int run_import_urdf(const ImportUrdfArgs& a) {
  const std::filesystem::path out = std::filesystem::absolute(a.out);
  if (std::filesystem::is_directory(out)) throw InputError("--out: " + a.out + ": is a directory (expected the mechanism file to write)");
  check_output_directory(out.parent_path(), "--out");
  UrdfImportOptions options;
  options.extras = a.extras;
  for (const std::string& p : a.packages) {
    const auto eq = p.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == p.size()) {
      throw InputError("--package: '" + p + "': expected NAME=DIR (package://NAME/... is read from DIR)");
    }
    const std::filesystem::path dir = p.substr(eq + 1);
    if (!std::filesystem::is_directory(dir)) throw InputError("--package: " + dir.string() + ": not a directory (expected the folder of package '" + p.substr(0, eq) + "')");
    options.packages[p.substr(0, eq)] = dir;
  }
  if (const char* ros = std::getenv("ROS_PACKAGE_PATH")) options.ros_package_path = ros;
  const UrdfConversion c = import_urdf(a.urdf, out, options);
  for (const auto& w : c.warnings) std::cerr << "lctrack import-urdf: warning: " << w << "\n";
  const auto& links = c.mechanism["links"];
  std::string joints;
  for (const auto& l : links)
    if (l.contains("joint")) joints += (joints.empty() ? "" : ", ") + l["joint"]["name"].get<std::string>();
  std::cout << "wrote " << a.out << " (mechanism '" << c.mechanism["name"].get<std::string>() << "'): " << links.size() << " links from "
            << c.urdf_links << " URDF links (" << c.merged_links << " merged by fixed joints), joints: " << (joints.empty() ? "none" : joints)
            << ", " << c.mechanism["constraints"].size() << " constraints";
  if (!c.joined_meshes.empty()) std::cout << ", " << c.joined_meshes.size() << " joined meshes in " << c.joined_meshes.front().first.parent_path().string();
  std::cout << "\n";
  return kExitOk;
}

std::function<int()> setup_import_urdf(CLI::App& app) {
  auto a = std::make_shared<ImportUrdfArgs>();
  CLI::App* sub = app.add_subcommand("import-urdf", "Convert a URDF robot description into a mechanism file");
  sub->add_option("urdf", a->urdf, "the URDF file")->required();
  sub->add_option("--out", a->out, "output mechanism file (joined meshes go to <stem>_meshes/ beside it)")->required();
  sub->add_option("--extras", a->extras,
                  "side file (\"lctrack-urdf-extras/1\"): constraints, assembly, roles and colours URDF cannot express");
  sub->add_option("--package", a->packages, "NAME=DIR: where package://NAME/ is (repeatable; then ROS_PACKAGE_PATH, then the folders above the URDF)");
  return [a] { return run_import_urdf(*a); };
}

}  // namespace
}  // namespace lct::app

LCTRACK_REGISTER_COMMAND("import-urdf", lct::app::setup_import_urdf);
