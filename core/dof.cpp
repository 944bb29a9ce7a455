#include "core/dof.hpp"

#include <Eigen/SVD>
#include <sstream>

#include "core/constraints.hpp"
#include "core/kinematics.hpp"

namespace lct {
namespace {

std::string arithmetic(const GrueblerCount& count, int space) {
  std::ostringstream os;
  os << "F = " << space << "*" << count.moving_links << " - (";
  int sum = 0;
  for (std::size_t i = 0; i < count.terms.size(); ++i) {
    const int f = space == 6 ? count.terms[i].f_spatial : count.terms[i].f_planar;
    os << (i ? " + " : "") << (space - f);
    sum += space - f;
  }
  if (count.terms.empty()) os << "0";
  os << ") = " << space * count.moving_links << " - " << sum << " = "
     << space * count.moving_links - sum;
  return os.str();
}

}  // namespace

std::string GrueblerCount::spatial_arithmetic() const { return arithmetic(*this, 6); }
std::string GrueblerCount::planar_arithmetic() const { return arithmetic(*this, 3); }

GrueblerCount gruebler_count(const Mechanism& model) {
  validate(model);
  GrueblerCount count;
  count.moving_links = model.num_links() - 1;
  for (const Joint& j : model.joints) {
    count.terms.push_back(
        {j.name, j.type == JointType::kRevolute ? "revolute" : "prismatic", 1, 1});
  }
  for (const Constraint& c : model.constraints) {
    if (c.type == ConstraintType::kPointOnLine) {
      count.terms.push_back({c.name, "point-on-line", 4, 2});
    } else {
      count.terms.push_back({c.name, "point-on-point", 3, 1});
    }
  }
  count.joints = static_cast<int>(count.terms.size());
  count.spatial = 6 * count.moving_links;
  count.planar = 3 * count.moving_links;
  for (const GrueblerTerm& t : count.terms) {
    count.spatial -= 6 - t.f_spatial;
    count.planar -= 3 - t.f_planar;
  }
  return count;
}

NumericDof numeric_dof(const Mechanism& model, const State& state) {
  ChainData data = make_chain_data(model);
  forward_kinematics(model, state, data);
  const int n = model.num_joints();
  MatX J(constraint_rows(model), 6 + n);
  constraint_jacobian(model, data, J);
  NumericDof out;
  out.joints = n;
  if (J.rows() == 0 || n == 0) {
    out.dof = n;
    out.singular_values = VecX::Zero(0);
    return out;
  }
  const Eigen::JacobiSVD<MatX> svd(J.rightCols(n));
  out.singular_values = svd.singularValues();
  const double sigma_max = out.singular_values.size() ? out.singular_values[0] : 0.0;
  out.tolerance = kDofRankTolerance * sigma_max;
  for (Eigen::Index i = 0; i < out.singular_values.size(); ++i) {
    if (out.singular_values[i] > out.tolerance) ++out.rank;
  }
  out.dof = n - out.rank;
  return out;
}

}  // namespace lct
