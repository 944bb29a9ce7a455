#include "core/mechanism.hpp"

#include <cmath>
#include <sstream>

#include "core/error.hpp"

namespace lct {
namespace {

bool all_finite(const Eigen::Ref<const MatX>& m) { return m.allFinite(); }

[[noreturn]] void fail(const Mechanism& model, const std::string& where, const std::string& what) {
  std::ostringstream os;
  os << "mechanism '" << model.name << "': " << where << ": " << what;
  throw InputError(os.str());
}

}  // namespace

void validate(const Mechanism& model) {
  const int n_links = model.num_links();
  if (n_links < 1) fail(model, "links", "expected at least one link (the base)");
  if (model.num_joints() != n_links - 1) {
    fail(model, "joints",
         "expected one joint per non-root link (" + std::to_string(n_links - 1) + "), got " +
             std::to_string(model.num_joints()));
  }
  for (int k = 0; k < n_links; ++k) {
    const Link& link = model.links[k];
    const std::string where = "links[" + std::to_string(k) + "] '" + link.name + "'";
    if (k == 0 && link.parent != -1) fail(model, where, "the root link must have parent -1");
    if (k > 0 && (link.parent < 0 || link.parent >= k)) {
      fail(model, where + ".parent",
           "expected the index of an earlier link (0.." + std::to_string(k - 1) +
               "); a later or own index would form a cycle or a forward reference, got " +
               std::to_string(link.parent));
    }
    if (!all_finite(link.T_base_link_zero.matrix())) fail(model, where, "non-finite pose");
  }
  for (int j = 0; j < model.num_joints(); ++j) {
    const Joint& joint = model.joints[j];
    const std::string where = "joints[" + std::to_string(j) + "] '" + joint.name + "'";
    if (!joint.xi.allFinite()) fail(model, where + ".twist", "non-finite twist");
    const Vec3 w = joint.xi.head<3>();
    const Vec3 v = joint.xi.tail<3>();
    if (joint.type == JointType::kRevolute) {
      if (std::abs(w.norm() - 1.0) > 1e-9) fail(model, where + ".axis", "expected a unit rotation axis, got |ω| = " + std::to_string(w.norm()));
      if (std::abs(w.dot(v)) > 1e-9) fail(model, where, "a revolute twist has no pitch: expected ω·v = 0");
    } else {
      if (w.norm() != 0.0) fail(model, where + ".axis", "a prismatic twist has ω = 0");
      if (std::abs(v.norm() - 1.0) > 1e-9) fail(model, where + ".axis", "expected a unit direction");
    }
    if (std::isnan(joint.lower) || std::isnan(joint.upper) || joint.lower > joint.upper) {
      fail(model, where + ".limits", "expected lower <= upper");
    }
  }
  for (std::size_t c = 0; c < model.constraints.size(); ++c) {
    const Constraint& con = model.constraints[c];
    const std::string where = "constraints[" + std::to_string(c) + "] '" + con.name + "'";
    if (con.link_a < 0 || con.link_a >= n_links) fail(model, where + ".link_a", "unknown link index " + std::to_string(con.link_a));
    if (con.link_b < 0 || con.link_b >= n_links) fail(model, where + ".link_b", "unknown link index " + std::to_string(con.link_b));
    if (con.link_a == con.link_b) fail(model, where, "a constraint between a link and itself holds trivially");
    if (!con.p_a.allFinite() || !con.p_b.allFinite()) fail(model, where, "non-finite point");
    if (con.type == ConstraintType::kPointOnLine) {
      if (!con.line_b.n.allFinite() || !con.line_b.m.allFinite()) fail(model, where + ".line", "non-finite line");
      if (std::abs(con.line_b.n.norm() - 1.0) > 1e-9) fail(model, where + ".line", "expected a unit direction n");
      if (std::abs(con.line_b.n.dot(con.line_b.m)) > 1e-9) fail(model, where + ".line", "expected n·m = 0 (Plücker condition)");
    }
  }
}

double wrap_angle(double radians) {
  double a = std::remainder(radians, 2.0 * M_PI);  // [−π, π]
  if (a <= -M_PI) a += 2.0 * M_PI;
  return a;
}

double joint_difference(const Joint& joint, double from, double to) {
  return joint.type == JointType::kRevolute ? wrap_angle(to - from) : to - from;
}

}  // namespace lct
