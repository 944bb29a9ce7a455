#pragma once
/// Forward kinematics of a kinematic tree as a product of exponentials (eq. 4
/// of the reference paper) and the Jacobian of a point on a link with respect
/// to χ = (δξ_base, δθ_1..δθ_n) (6 + n columns, eq. 7 linearised).
///
/// Pinocchio's Model/Data split: Mechanism is constant, ChainData holds the
/// per-call poses and twists. forward_kinematics and point_jacobian do not
/// allocate; make_chain_data allocates once.
#include <vector>

#include "core/mechanism.hpp"
#include "core/se3.hpp"
#include "core/types.hpp"

namespace lct {

struct ChainData {
  /// Pose of each link (mesh) frame in the base frame at the current θ:
  /// Π_{j root→k} exp(θ_j ξ_j^) · T_base_link_zero[k].
  std::vector<SE3> T_base_link;
  /// Pose of each link in the world: T_world_base · T_base_link[k].
  std::vector<SE3> T_world_link;
  /// Current world-frame twist of each joint, ξ_j,world = Ad(T_world_base ·
  /// Π_{i root→parent(k)} exp(θ_i ξ_i^)) ξ_j, so that d x_world / dθ_j =
  /// ω × x + v for every point x moved by joint j.
  std::vector<Twist> xi_world;
  /// T_world_base · Π_{j root→k} exp(θ_j ξ_j^) for each link (the motion part,
  /// without T_base_link_zero); index 0 is T_world_base.
  std::vector<SE3> T_world_motion;
  /// Joints on the path root→k for each link, root first (precomputed).
  std::vector<std::vector<int>> path_joints;
  /// on_path[k * num_joints + j] != 0 iff joint j moves link k.
  std::vector<char> on_path;
  int num_joints = 0;

  bool moves(int link, int joint) const {
    return on_path[static_cast<std::size_t>(link) * num_joints + joint] != 0;
  }
};

/// Validates the model (throws InputError, see validate()) and allocates the
/// data for it, with the ancestor lists precomputed. Poses start at identity.
ChainData make_chain_data(const Mechanism& model);

/// Eq. 4: T_world_link[k] = T_world_base · Π_{j root→k} exp(θ_j ξ_j^) ·
/// T_base_link_zero[k], for every link, plus the world twists of the joints.
/// Throws InputError when θ or the base pose has non-finite values;
/// std::logic_error when θ has the wrong size or the data was made for
/// another model size (programming errors). No allocation.
void forward_kinematics(const Mechanism& model, const State& state, ChainData& data);

/// J (3 × (6 + n)) = d p_world / d χ for a point p_world (m) fixed to `link`,
/// at the configuration of the last forward_kinematics call. χ = (δξ, δθ):
/// the base is perturbed on the LEFT in the world frame, T_world_base ←
/// exp_se3(δξ) · T_world_base, so its columns are [−p^  I] (rotation first);
/// the column of joint j is ω_j × p + v_j with ξ_j,world, and zero when j is
/// not on the path root→link. Units: m/rad, m/m. Throws std::logic_error on a
/// bad link index or J size. No allocation.
void point_jacobian(const Mechanism& model, const ChainData& data, int link, const Vec3& p_world,
                    Eigen::Ref<MatX> J);

/// The update that point_jacobian differentiates: T_world_base ←
/// exp_se3(δξ) · T_world_base, θ ← θ + δθ for delta_chi = (δξ, δθ) of size
/// 6 + n. Throws std::logic_error on a size mismatch, InputError on
/// non-finite values.
State retract(const State& state, const VecX& delta_chi);

}  // namespace lct
