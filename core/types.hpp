#pragma once
/// Basic Eigen aliases shared by every lctrack module.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace lct {

using Vec3 = Eigen::Vector3d;
using Vec4 = Eigen::Vector4d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat3 = Eigen::Matrix3d;
using Mat4 = Eigen::Matrix4d;
using Mat6 = Eigen::Matrix<double, 6, 6>;
using VecX = Eigen::VectorXd;
using MatX = Eigen::MatrixXd;
/// A rigid motion in SE(3). Names carry frames: T_world_base maps base to world.
using SE3 = Eigen::Isometry3d;

/// A twist ξ = (ω, v) with the ROTATION FIRST, as in the reference paper (eq. 2).
/// Sophus and Pinocchio order (v, ω); lctrack never does.
using Twist = Vec6;

}  // namespace lct
