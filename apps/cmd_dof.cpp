/// `lctrack dof --scenario FILE [--json]`: links, joints, constraint rows,
/// Grübler's count (eq. 10, spatial and planar, with the arithmetic) and the
/// numeric DOF from the rank of the constraint Jacobian at the scenario's
/// frame-0 ground truth, with a sentence when they differ.
#include <iostream>
#include <memory>
#include <sstream>

#include <nlohmann/json.hpp>

#include "apps/commands.hpp"
#include "core/constraints.hpp"
#include "core/dof.hpp"
#include "scenarios/ground_truth.hpp"
#include "scenarios/scenario.hpp"

namespace lct::app {
namespace {

struct DofOptions {
  std::string scenario;
  bool json = false;
};

std::string differs_sentence(const char* which, int count, int numeric) {
  std::ostringstream os;
  os << "The " << which << " Grübler count (" << count << ") differs from the numeric DOF (" << numeric
     << "): the count holds only when the constraints are independent";
  if (std::string(which) == "spatial") os << " and the motion is spatial";
  os << "; the rank of the constraint Jacobian is the truth.";
  return os.str();
}

int run_dof(const DofOptions& opt) {
  const Scenario scenario = load_scenario(opt.scenario);
  for (const auto& w : scenario.warnings) std::cerr << "lctrack dof: warning: " << w << "\n";
  const Mechanism& m = scenario.mechanism;
  const GrueblerCount count = gruebler_count(m);
  const State state = ground_truth_state(scenario, 0);
  const NumericDof dof = numeric_dof(m, state);
  int revolute = 0, on_line = 0;
  for (const Joint& j : m.joints) revolute += j.type == JointType::kRevolute;
  for (const Constraint& c : m.constraints) on_line += c.type == ConstraintType::kPointOnLine;
  const int prismatic = m.num_joints() - revolute;
  const int on_point = static_cast<int>(m.constraints.size()) - on_line;
  const int rows = constraint_rows(m);

  if (opt.json) {
    nlohmann::ordered_json j;
    j["scenario"] = opt.scenario;
    j["mechanism"] = m.name;
    j["planar"] = m.planar;
    j["links"] = m.num_links();
    j["moving_links"] = count.moving_links;
    j["joints"] = m.num_joints();
    j["joint_kinds"] = {{"revolute", revolute}, {"prismatic", prismatic}};
    j["constraints"] = {{"point_on_line", on_line}, {"point_on_point", on_point}};
    j["constraint_rows"] = rows;
    j["gruebler"] = {{"spatial", count.spatial},
                     {"planar", count.planar},
                     {"spatial_arithmetic", count.spatial_arithmetic()},
                     {"planar_arithmetic", count.planar_arithmetic()}};
    j["numeric_dof"] = dof.dof;
    j["rank"] = dof.rank;
    j["rank_tolerance"] = dof.tolerance;
    j["singular_values"] = std::vector<double>(dof.singular_values.data(), dof.singular_values.data() + dof.singular_values.size());
    nlohmann::ordered_json notes = nlohmann::ordered_json::array();
    if (count.spatial != dof.dof) notes.push_back(differs_sentence("spatial", count.spatial, dof.dof));
    if (count.planar != dof.dof) notes.push_back(differs_sentence("planar", count.planar, dof.dof));
    j["notes"] = notes;
    std::cout << j.dump(2) << "\n";
    return kExitOk;
  }
  std::cout << "mechanism '" << m.name << "' (" << opt.scenario << ")" << (m.planar ? ", planar" : "") << "\n"
            << "links: " << m.num_links() << " (the base + " << count.moving_links << " moving)\n"
            << "joints: " << m.num_joints() << " (" << revolute << " revolute, " << prismatic << " prismatic)\n"
            << "constraints: " << m.constraints.size() << " (" << on_line << " point-on-line, " << on_point
            << " point-on-point), " << rows << " constraint rows\n"
            << "Grübler (eq. 10), N = " << count.moving_links << ", g = " << count.joints
            << " (joints + constraints counted as joints: revolute/prismatic f = 1, point-on-line f = 4 (planar 2), "
               "point-on-point f = 3 (planar 1)):\n"
            << "  spatial: " << count.spatial_arithmetic() << "\n"
            << "  planar:  " << count.planar_arithmetic() << "\n"
            << "numeric DOF: " << dof.dof << " (" << dof.joints << " joints - rank " << dof.rank << " of the " << rows << "x"
            << dof.joints << " constraint Jacobian at frame 0, base fixed; singular values above " << dof.tolerance
            << " count)\n";
  if (count.spatial != dof.dof) std::cout << differs_sentence("spatial", count.spatial, dof.dof) << "\n";
  if (count.planar != dof.dof) std::cout << differs_sentence("planar", count.planar, dof.dof) << "\n";
  return kExitOk;
}

std::function<int()> setup_dof(CLI::App& app) {
  auto opt = std::make_shared<DofOptions>();
  CLI::App* sub = app.add_subcommand("dof", "Degrees of freedom of a scenario's mechanism: Grübler's count and the numeric DOF");
  sub->add_option("--scenario", opt->scenario, "scenario file (JSON)")->required();
  sub->add_flag("--json", opt->json, "print JSON (keys gruebler.spatial, gruebler.planar, numeric_dof)");
  return [opt] { return run_dof(*opt); };
}

}  // namespace
}  // namespace lct::app

LCTRACK_REGISTER_COMMAND("dof", lct::app::setup_dof);
