#pragma once
/// The constant model of a line-constrained mechanism (Pinocchio's "Model"):
/// an open kinematic tree given as a product of exponentials (eq. 4 of the
/// reference paper) plus point-on-line / point-on-point constraints (eq. 11).
/// Per-call quantities live in State and ChainData (core/kinematics.hpp).
#include <limits>
#include <string>
#include <vector>

#include "core/plucker.hpp"
#include "core/types.hpp"

namespace lct {

enum class JointType { kRevolute, kPrismatic };

/// The joint between a link and its parent.
struct Joint {
  std::string name;
  JointType type = JointType::kRevolute;
  /// ξ_j = (ω, v) in the BASE frame at the zero configuration. Revolute:
  /// ω unit axis, v = -ω × q for a point q on the axis. Prismatic: ω = 0, v unit.
  Twist xi = Twist::Zero();
  /// Joint limits in rad (revolute) or m (prismatic); ±inf when unlimited.
  double lower = -std::numeric_limits<double>::infinity();
  double upper = std::numeric_limits<double>::infinity();
};

/// Roles decide how a link is used by the renderer and the tracker.
enum class LinkRole {
  kTracked,         ///< foreground, projected and segmented
  kStaticOccluder,  ///< rendered for depth/occlusion only, background for segmentation
  kHidden           ///< part of the kinematics, never rendered
};

struct Link {
  std::string name;
  /// Index of the parent link, -1 for the root (the base). Parents come before
  /// their children: parent < own index.
  int parent = -1;
  /// Pose of the link (mesh) frame in the base frame at the zero configuration.
  SE3 T_base_link_zero = SE3::Identity();
  LinkRole role = LinkRole::kTracked;
};

enum class ConstraintType {
  kPointOnLine,  ///< p (on link_a) × n − m = 0 for a line fixed to link_b; 3 rows, rank 2
  kPointOnPoint  ///< p_a − p_b = 0; 3 rows, rank 3
};

struct Constraint {
  std::string name;
  ConstraintType type = ConstraintType::kPointOnLine;
  int link_a = 0;
  Vec3 p_a = Vec3::Zero();  ///< point in link_a's frame
  int link_b = 0;           ///< 0 is the base (root) link
  /// kPointOnLine: the line in link_b's frame.
  PluckerLine line_b;
  /// kPointOnPoint: the point in link_b's frame.
  Vec3 p_b = Vec3::Zero();
};

/// Whole model. links[0] is the root; link k >= 1 is moved by joints[k - 1],
/// the joint to its parent ("joints are listed in the order of their links").
struct Mechanism {
  std::string name;
  std::vector<Link> links;
  std::vector<Joint> joints;
  std::vector<Constraint> constraints;
  /// Planar mechanisms move in a plane; used only for the planar Grübler count.
  bool planar = false;

  int num_links() const { return static_cast<int>(links.size()); }
  int num_joints() const { return static_cast<int>(joints.size()); }
  /// Index of the joint that moves link k (k >= 1).
  static int joint_of_link(int k) { return k - 1; }
  /// Index of the link moved by joint j.
  static int link_of_joint(int j) { return j + 1; }
};

/// Throws std::invalid_argument naming the offending element when the model
/// is inconsistent: sizes, parent order (cycles / forward references), zero or
/// non-finite axes, constraints on unknown links.
void validate(const Mechanism& model);

/// An angle wrapped to (−π, π].
double wrap_angle(double radians);

/// to − from for two values of `joint`: wrapped to (−π, π] for a revolute
/// joint (rad), as it is for a prismatic one (m).
double joint_difference(const Joint& joint, double from, double to);

/// The state of a mechanism: base pose and joint values (rad or m).
struct State {
  SE3 T_world_base = SE3::Identity();
  VecX theta;
};

}  // namespace lct
