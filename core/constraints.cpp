#include "core/constraints.hpp"

#include <algorithm>
#include <string>

#include "core/error.hpp"

namespace lct {
namespace {

/// World quantities of one constraint at the current configuration.
struct ConstraintGeometry {
  Vec3 p_a;          ///< constrained point of link_a, world
  Vec3 p_b;          ///< point-on-point: the point of link_b, world
  PluckerLine line;  ///< point-on-line: the line of link_b, world
};

ConstraintGeometry geometry(const Constraint& c, const ChainData& data) {
  ConstraintGeometry g;
  g.p_a = data.T_world_link[c.link_a] * c.p_a;
  if (c.type == ConstraintType::kPointOnLine) {
    g.line = transform(data.T_world_link[c.link_b], c.line_b);
  } else {
    g.p_b = data.T_world_link[c.link_b] * c.p_b;
  }
  return g;
}

/// Change of the residual of one constraint under the world twist xi applied
/// to link_a (when moves_a) and link_b (when moves_b).
Vec3 residual_derivative(const Constraint& c, const ConstraintGeometry& g, const Twist& xi,
                         bool moves_a, bool moves_b) {
  const Vec3 dp_a = moves_a ? twist_velocity(xi, g.p_a) : Vec3::Zero();
  if (c.type == ConstraintType::kPointOnLine) {
    Vec3 d = dp_a.cross(g.line.n);
    if (moves_b) {
      const Vec3 w = xi.head<3>();
      const Vec3 v = xi.tail<3>();
      const Vec3 dn = w.cross(g.line.n);
      const Vec3 dm = w.cross(g.line.m) + v.cross(g.line.n);
      d += g.p_a.cross(dn) - dm;
    }
    return d;
  }
  const Vec3 dp_b = moves_b ? twist_velocity(xi, g.p_b) : Vec3::Zero();
  return dp_a - dp_b;
}

void check_data(const Mechanism& model, const ChainData& data, const char* where) {
  if (static_cast<int>(data.T_world_link.size()) != model.num_links()) {
    throw std::logic_error(std::string(where) + ": ChainData has " +
                     std::to_string(data.T_world_link.size()) + " links, mechanism '" +
                     model.name + "' has " + std::to_string(model.num_links()));
  }
}

}  // namespace

void constraint_residual(const Mechanism& model, const ChainData& data, Eigen::Ref<VecX> r) {
  check_data(model, data, "constraint_residual");
  if (r.size() != constraint_rows(model)) {
    throw std::logic_error("constraint_residual: r has " + std::to_string(r.size()) +
                     " rows, expected " + std::to_string(constraint_rows(model)) +
                     " (3 per constraint)");
  }
  for (std::size_t i = 0; i < model.constraints.size(); ++i) {
    const Constraint& c = model.constraints[i];
    const ConstraintGeometry g = geometry(c, data);
    r.segment<3>(3 * i) =
        c.type == ConstraintType::kPointOnLine ? residual(g.line, g.p_a) : Vec3(g.p_a - g.p_b);
  }
}

void constraint_jacobian(const Mechanism& model, const ChainData& data, Eigen::Ref<MatX> J) {
  check_data(model, data, "constraint_jacobian");
  const int n = model.num_joints();
  if (J.rows() != constraint_rows(model) || J.cols() != 6 + n) {
    throw std::logic_error("constraint_jacobian: J is " + std::to_string(J.rows()) + "x" +
                     std::to_string(J.cols()) + ", expected " +
                     std::to_string(constraint_rows(model)) + "x" + std::to_string(6 + n));
  }
  for (std::size_t i = 0; i < model.constraints.size(); ++i) {
    const Constraint& c = model.constraints[i];
    const ConstraintGeometry g = geometry(c, data);
    auto rows = J.middleRows<3>(3 * i);
    for (int col = 0; col < 6; ++col) {
      rows.col(col) = residual_derivative(c, g, Twist::Unit(col), true, true);
    }
    for (int j = 0; j < n; ++j) {
      const bool moves_a = data.moves(c.link_a, j);
      const bool moves_b = data.moves(c.link_b, j);
      rows.col(6 + j) = (moves_a || moves_b)
                            ? residual_derivative(c, g, data.xi_world[j], moves_a, moves_b)
                            : Vec3::Zero();
    }
  }
}

double constraint_deviation(const Mechanism& model, const ChainData& data) {
  check_data(model, data, "constraint_deviation");
  double worst = 0.0;
  for (const Constraint& c : model.constraints) {
    const ConstraintGeometry g = geometry(c, data);
    const double d = c.type == ConstraintType::kPointOnLine ? distance(g.line, g.p_a)
                                                            : (g.p_a - g.p_b).norm();
    worst = std::max(worst, d);
  }
  return worst;
}

}  // namespace lct
