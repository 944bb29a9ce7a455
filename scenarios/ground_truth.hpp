#pragma once
/// Ground-truth state of a scenario frame from its motion law: the driving
/// values and base pose of the frame, then core's assemble() from the
/// mechanism's deterministic assembly guess (AssemblySpec), so frame k never
/// depends on which frames were computed before it.
#include "core/assembly.hpp"
#include "core/mechanism.hpp"
#include "scenarios/scenario.hpp"

namespace lct {

/// The assembled state of `frame` (0 ≤ frame < motion.frames is not
/// required: the law is evaluated at any frame). Constraints hold to
/// AssemblyOptions::tolerance_m (1e-12 m). Throws InputError naming the
/// scenario, the frame and the driving values when the configuration is
/// unreachable (the solve does not converge), and naming the link when a
/// link pose is not finite or lies beyond 1e6 m (e.g. a driving speed of
/// 1e300 deg per frame, a base 1e300 m away).
State ground_truth_state(const Scenario& scenario, int frame);

/// The same for explicit driving values and base pose (e.g. a test sweeping
/// the crank angle); `what` names the caller's context in the error.
State assemble_from_guess(const Mechanism& mechanism, const AssemblySpec& assembly, const SE3& T_world_base,
                          const VecX& driving_values, const std::string& what);

}  // namespace lct
