/// `lctrack mesh-defects --scenario FILE --out FILE [--holes N]
/// [--hole-radius R] [--noise SIGMA] [--seed S]`: writes a mechanism file whose
/// tracked meshes look like laser scans (holes, vertex noise; paper fig. 8),
/// with the new meshes in "<out stem>_meshes/" beside it. `track --model` takes it.
#include <iostream>
#include <memory>

#include "apps/commands.hpp"
#include "core/error.hpp"
#include "scenarios/input_limits.hpp"
#include "scenarios/io_util.hpp"
#include "scenarios/mesh_defects.hpp"
#include "scenarios/scenario.hpp"

namespace lct::app {
namespace {

struct MeshDefectsArgs {
  std::string scenario;
  std::string out;
  MeshDefectOptions options;
};

int run_mesh_defects(const MeshDefectsArgs& a) {
  // The mechanism file and its "<stem>_meshes/" folder go beside each other.
  const std::filesystem::path out = std::filesystem::absolute(a.out);
  check_output_directory(out.parent_path(), "--out");
  check_output_directory(out.parent_path() / (out.stem().string() + "_meshes"), "--out");
  if (std::filesystem::is_directory(out)) throw InputError("--out: " + a.out + ": is a directory (expected the mechanism file to write)");
  std::vector<std::string> warnings;
  const MechanismModel model = load_mechanism(a.scenario, &warnings);
  for (const auto& w : warnings) std::cerr << "lctrack mesh-defects: warning: " << w << "\n";
  const std::vector<MeshDefectReport> reports = write_mesh_defects_variant(model, a.out, a.options);
  std::cout << "wrote " << a.out << " (mechanism '" << model.mechanism.name << "', seed " << a.options.seed << ")\n";
  for (std::size_t k = 0; k < reports.size(); ++k) {
    if (reports[k].triangles_before == 0) continue;
    std::cout << "  " << model.mechanism.links[k].name << ": " << reports[k].hole_centers.size() << " holes, "
              << reports[k].triangles_before << " -> " << reports[k].triangles_after << " triangles\n";
  }
  return kExitOk;
}

std::function<int()> setup_mesh_defects(CLI::App& app) {
  auto a = std::make_shared<MeshDefectsArgs>();
  CLI::App* sub = app.add_subcommand("mesh-defects", "Write a tracking model whose meshes have laser-scan holes and vertex noise");
  sub->add_option("--scenario", a->scenario, "scenario (or mechanism) file")->required();
  sub->add_option("--out", a->out, "output mechanism file (meshes go to <stem>_meshes/ beside it)")->required();
  sub->add_option("--holes", a->options.holes, "holes per tracked mesh")->capture_default_str()->check(CLI::Range(0, limits::kMaxMeshHoles));
  sub->add_option("--hole-radius", a->options.hole_radius_m, "hole radius, m")->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_option("--noise", a->options.noise_sigma_m, "vertex noise sigma per axis, m")->capture_default_str()->check(CLI::NonNegativeNumber);
  sub->add_option("--seed", a->options.seed, "random seed")->capture_default_str();
  return [a] { return run_mesh_defects(*a); };
}

}  // namespace
}  // namespace lct::app

LCTRACK_REGISTER_COMMAND("mesh-defects", lct::app::setup_mesh_defects);
