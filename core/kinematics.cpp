#include "core/kinematics.hpp"

#include <cassert>
#include <string>

#include "core/error.hpp"

namespace lct {

ChainData make_chain_data(const Mechanism& model) {
  validate(model);
  const int n_links = model.num_links();
  const int n_joints = model.num_joints();
  ChainData data;
  data.num_joints = n_joints;
  data.T_base_link.assign(n_links, SE3::Identity());
  data.T_world_link.assign(n_links, SE3::Identity());
  data.T_world_motion.assign(n_links, SE3::Identity());
  data.xi_world.assign(n_joints, Twist::Zero());
  data.path_joints.assign(n_links, {});
  data.on_path.assign(static_cast<std::size_t>(n_links) * n_joints, 0);
  for (int k = 1; k < n_links; ++k) {
    const int parent = model.links[k].parent;
    data.path_joints[k] = data.path_joints[parent];
    data.path_joints[k].push_back(Mechanism::joint_of_link(k));
    for (int j : data.path_joints[k]) data.on_path[static_cast<std::size_t>(k) * n_joints + j] = 1;
  }
  return data;
}

void forward_kinematics(const Mechanism& model, const State& state, ChainData& data) {
  const int n_links = model.num_links();
  const int n_joints = model.num_joints();
  if (state.theta.size() != n_joints) {
    throw std::logic_error("forward_kinematics: state.theta has " + std::to_string(state.theta.size()) +
                     " values, mechanism '" + model.name + "' has " + std::to_string(n_joints) +
                     " joints");
  }
  if (!state.theta.allFinite()) {
    throw InputError("forward_kinematics: state.theta of mechanism '" + model.name +
                     "' has non-finite values");
  }
  if (!state.T_world_base.matrix().allFinite()) {
    throw InputError("forward_kinematics: state.T_world_base of mechanism '" + model.name +
                     "' has non-finite values");
  }
  if (static_cast<int>(data.T_world_link.size()) != n_links || data.num_joints != n_joints) {
    throw std::logic_error("forward_kinematics: ChainData was made for another mechanism (" +
                     std::to_string(data.T_world_link.size()) + " links, expected " +
                     std::to_string(n_links) + "); call make_chain_data");
  }
  data.T_world_motion[0] = state.T_world_base;
  for (int k = 0; k < n_links; ++k) {
    if (k > 0) {
      const int j = Mechanism::joint_of_link(k);
      const SE3& T_parent = data.T_world_motion[model.links[k].parent];
      data.xi_world[j] = adjoint_apply(T_parent, model.joints[j].xi);
      data.T_world_motion[k] = T_parent * exp_se3(state.theta[j] * model.joints[j].xi);
    }
    data.T_world_link[k] = data.T_world_motion[k] * model.links[k].T_base_link_zero;
  }
  const SE3 T_base_world = state.T_world_base.inverse();
  for (int k = 0; k < n_links; ++k) data.T_base_link[k] = T_base_world * data.T_world_link[k];
}

void point_jacobian(const Mechanism& model, const ChainData& data, int link, const Vec3& p_world,
                    Eigen::Ref<MatX> J) {
  const int n_joints = model.num_joints();
  if (link < 0 || link >= model.num_links()) {
    throw std::logic_error("point_jacobian: link index " + std::to_string(link) +
                     " is outside 0.." + std::to_string(model.num_links() - 1));
  }
  if (J.rows() != 3 || J.cols() != 6 + n_joints) {
    throw std::logic_error("point_jacobian: J is " + std::to_string(J.rows()) + "x" +
                     std::to_string(J.cols()) + ", expected 3x" + std::to_string(6 + n_joints));
  }
  assert(data.num_joints == n_joints);
  J.leftCols<3>() = -hat(p_world);
  J.middleCols<3>(3).setIdentity();
  J.rightCols(n_joints).setZero();
  for (int k = link; k > 0; k = model.links[k].parent) {
    const int j = Mechanism::joint_of_link(k);
    J.col(6 + j) = twist_velocity(data.xi_world[j], p_world);
  }
}

State retract(const State& state, const VecX& delta_chi) {
  const Eigen::Index n = state.theta.size();
  if (delta_chi.size() != 6 + n) {
    throw std::logic_error("retract: delta_chi has " + std::to_string(delta_chi.size()) +
                     " values, expected 6 + " + std::to_string(n) + " (base twist, joints)");
  }
  if (!delta_chi.allFinite()) throw InputError("retract: delta_chi has non-finite values");
  State out;
  out.T_world_base = nearest_rigid(exp_se3(delta_chi.head<6>()) * state.T_world_base);
  out.theta = state.theta + delta_chi.tail(n);
  return out;
}

}  // namespace lct
