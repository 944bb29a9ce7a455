#include "scenarios/ground_truth.hpp"

#include <cmath>
#include <sstream>

#include "core/error.hpp"
#include "core/kinematics.hpp"

namespace lct {
namespace {
/// Farthest a link may be from the world origin, m (renderers work in float).
constexpr double kMaxWorldCoordinateM = 1e6;
}  // namespace

State assemble_from_guess(const Mechanism& mechanism, const AssemblySpec& assembly, const SE3& T_world_base,
                          const VecX& driving_values, const std::string& what) {
  const VecX guess = assembly.initial_guess(driving_values);
  const AssemblyResult result = assemble(mechanism, T_world_base, assembly.driving_joints, driving_values, guess);
  if (!result.converged) {
    std::ostringstream os;
    os << what << ": the mechanism '" << mechanism.name << "' cannot be assembled at";
    for (std::size_t d = 0; d < assembly.driving_joints.size(); ++d) {
      const Joint& joint = mechanism.joints[static_cast<std::size_t>(assembly.driving_joints[d])];
      const double v = driving_values[static_cast<Eigen::Index>(d)];
      os << " " << joint.name << " = "
         << (joint.type == JointType::kRevolute ? v * 180.0 / M_PI : v * 1e3)
         << (joint.type == JointType::kRevolute ? " deg" : " mm");
    }
    os << " (constraint deviation " << result.residual_m << " m after " << result.iterations
       << " iterations; expected a reachable configuration): " << result.message;
    throw InputError(os.str());
  }
  // A converged solve can still be useless: a driving value of 1e298 rad
  // makes the link poses NaN, and a base 1e300 m away does not fit the
  // renderer's floats. Both are bad motion laws, found here, where the
  // scenario is named, and not as NaN in gt.json or deep in the renderer.
  ChainData chain = make_chain_data(mechanism);
  forward_kinematics(mechanism, result.state, chain);
  for (std::size_t k = 0; k < chain.T_world_link.size(); ++k) {
    const SE3& T = chain.T_world_link[k];
    if (!T.matrix().allFinite() || T.translation().cwiseAbs().maxCoeff() > kMaxWorldCoordinateM) {
      std::ostringstream os;
      os << what << ": link '" << mechanism.links[k].name << "' is at " << T.translation().transpose()
         << " m (expected finite poses within " << kMaxWorldCoordinateM << " m of the origin: check motion.driving and motion.base)";
      throw InputError(os.str());
    }
  }
  return result.state;
}

State ground_truth_state(const Scenario& scenario, int frame) {
  const std::string what = scenario.source.string() + ": scenario '" + scenario.name + "' frame " + std::to_string(frame);
  return assemble_from_guess(scenario.mechanism, scenario.assembly, scenario.motion.base_pose(frame),
                             scenario.motion.driving_values(frame), what);
}

}  // namespace lct
