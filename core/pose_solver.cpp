#include "core/pose_solver.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include "core/constraints.hpp"
#include "core/error.hpp"
#include "core/se3.hpp"

namespace lct {
namespace {

/// Adds λ·max(diag, floor) to the diagonal of A (Marquardt scaling).
void add_damping(Eigen::Ref<MatX> A, double lambda) {
  const double max_diag = A.diagonal().maxCoeff();
  const double floor = std::max(1e-12 * max_diag, 1e-30);
  for (Eigen::Index i = 0; i < A.rows(); ++i) A(i, i) += lambda * std::max(A(i, i), floor);
}

}  // namespace

double robust_rho(RobustLoss loss, double s, double k) {
  const double k2 = k * k;
  switch (loss) {
    case RobustLoss::kNone:
      return s;
    case RobustLoss::kHuber:
      return s <= k2 ? s : 2.0 * k * std::sqrt(s) - k2;
    case RobustLoss::kTukey: {
      if (s >= k2) return k2 / 3.0;
      const double u = 1.0 - s / k2;
      return k2 / 3.0 * (1.0 - u * u * u);
    }
  }
  return s;
}

const char* termination_name(TerminationType t) {
  switch (t) {
    case TerminationType::kConverged: return "converged";
    case TerminationType::kMaxIterations: return "max_iterations";
    case TerminationType::kNoProgress: return "no_progress";
    case TerminationType::kNothingToSolve: return "nothing_to_solve";
    case TerminationType::kConstraintsOnly: return "constraints_only";
    case TerminationType::kRankDeficient: return "rank_deficient";
    case TerminationType::kNonFinite: return "non_finite";
  }
  return "?";
}

double robust_weight(RobustLoss loss, double s, double k) {
  const double k2 = k * k;
  switch (loss) {
    case RobustLoss::kNone:
      return 1.0;
    case RobustLoss::kHuber:
      return s <= k2 ? 1.0 : k / std::sqrt(s);
    case RobustLoss::kTukey: {
      if (s >= k2) return 0.0;
      const double u = 1.0 - s / k2;
      return u * u;
    }
  }
  return 1.0;
}

std::optional<OptionError> SolverOptions::check() const {
  const auto bad = option_error;
  if (!(std::isfinite(constraint_weight) && constraint_weight > 0.0))
    return bad("constraint_weight", constraint_weight, "a finite value > 0");
  if (max_iterations < 1) return bad("max_iterations", max_iterations, "an integer >= 1");
  if (!(std::isfinite(lm_initial_lambda) && lm_initial_lambda >= 0.0))
    return bad("lm_initial_lambda", lm_initial_lambda, "a finite value >= 0");
  if (!(lm_max_lambda > lm_initial_lambda)) return bad("lm_max_lambda", lm_max_lambda, "a value > lm_initial_lambda");
  if (!(function_tolerance >= 0.0)) return bad("function_tolerance", function_tolerance, "a value >= 0");
  if (!(step_tolerance >= 0.0)) return bad("step_tolerance", step_tolerance, "a value >= 0 (rad or m)");
  if (!(std::isfinite(robust_scale_m) && robust_scale_m > 0.0))
    return bad("robust_scale_m", robust_scale_m, "a finite value > 0 (m)");
  if (!(hard_tolerance_m > 0.0)) return bad("hard_tolerance_m", hard_tolerance_m, "a value > 0 (m)");
  if (max_restoration_iterations < 1)
    return bad("max_restoration_iterations", max_restoration_iterations, "an integer >= 1");
  return std::nullopt;
}

bool SolverOptions::is_valid(std::string* why) const { return valid_or_explain(check(), "SolverOptions", why); }

std::string SolverSummary::brief_report() const {
  std::ostringstream os;
  os << termination_name(termination_type) << ": " << iterations << " iterations ("
     << accepted_steps << " accepted), " << num_correspondences << " correspondences, cost "
     << initial_cost << " -> " << final_cost << " m², constraint deviation "
     << constraint_deviation_m << " m; " << termination;
  return os.str();
}

void LinkSystem::reset(int num_links) {
  links_.resize(static_cast<std::size_t>(num_links));
  for (LinkNormalEquations& l : links_) {
    l.H.setZero();
    l.g.setZero();
    l.used = false;
  }
}

LinkNormalEquations& LinkSystem::at(int link) {
  if (link < 0 || link >= num_links())
    throw std::logic_error("LinkSystem: link " + std::to_string(link) + " is outside 0.." +
                           std::to_string(num_links() - 1));
  return links_[static_cast<std::size_t>(link)];
}

void LinkSystem::add(int link, const Mat6& H, const Vec6& g) {
  LinkNormalEquations& l = at(link);
  l.H += H;
  l.g += g;
  l.used = true;
}

void PointOnRayBlock::set(const Mechanism& model, const std::vector<Correspondence>* corrs, RobustLoss loss,
                          double robust_scale_m) {
  corrs_ = corrs;
  loss_ = loss;
  scale_m_ = robust_scale_m;
  non_finite_.clear();
  const int links = model.num_links();
  if (!corrs_) return;
  for (std::size_t i = 0; i < corrs_->size(); ++i) {
    const Correspondence& c = (*corrs_)[i];
    // The message text is built only on failure: this loop runs on every solve.
    auto fail = [i](const std::string& what) {
      throw std::logic_error("solve_pose: correspondences[" + std::to_string(i) + "]" + what);
    };
    if (c.link < 0 || c.link >= links)
      fail(".link = " + std::to_string(c.link) + " is outside 0.." + std::to_string(links - 1));
    // A non-finite number is data, not a bug: the solve reports it (kNonFinite).
    if (non_finite_.empty()) {
      const char* field = !c.p_link.allFinite()                                        ? ".p_link"
                          : !c.ray_world.n.allFinite() || !c.ray_world.m.allFinite() ? ".ray_world"
                          : !std::isfinite(c.weight)                                 ? ".weight"
                                                                                     : nullptr;
      if (field) non_finite_ = "correspondences[" + std::to_string(i) + "]" + field;
    }
    if (c.ray_world.n.allFinite() && std::abs(c.ray_world.n.squaredNorm() - 1.0) > 2e-6)
      fail(".ray_world.n: expected a unit direction, |n| = " + std::to_string(c.ray_world.n.norm()));
    if (c.weight < 0.0) fail(".weight: expected a value >= 0, got " + std::to_string(c.weight));
  }
  if (irls_weight_.size() < corrs_->size()) irls_weight_.resize(corrs_->size());
  local_.reset(links);
}

double PointOnRayBlock::evaluate(const ChainData& data, bool at_iterate) {
  if (!corrs_ || corrs_->empty()) return 0.0;
  const std::vector<Correspondence>& corrs = *corrs_;
  const double inv_n = 1.0 / static_cast<double>(corrs.size());
  double total = 0.0;
  for (std::size_t i = 0; i < corrs.size(); ++i) {
    const Correspondence& c = corrs[i];
    const Vec3 p = data.T_world_link[c.link] * c.p_link;
    const double s = residual(c.ray_world, p).squaredNorm();
    total += c.weight * inv_n * robust_rho(loss_, s, scale_m_);
    if (at_iterate) irls_weight_[i] = robust_weight(loss_, s, scale_m_);
  }
  return total;
}

void PointOnRayBlock::linearize(const ChainData& data, LinkSystem& system) {
  if (!corrs_ || corrs_->empty()) return;
  const std::vector<Correspondence>& corrs = *corrs_;
  local_.reset(system.num_links());
  const double inv_n = 1.0 / static_cast<double>(corrs.size());
  for (std::size_t i = 0; i < corrs.size(); ++i) {
    const Correspondence& c = corrs[i];
    const double s2 = c.weight * inv_n * irls_weight_[i];
    if (s2 == 0.0) continue;
    const Vec3 p = data.T_world_link[c.link] * c.p_link;
    const Vec3& n = c.ray_world.n;
    const Vec3 r = p.cross(n) - c.ray_world.m;
    // Rows: dr = −n^ dp, dp = B δξ_link with B = [−p^ I] (world twist of the link).
    // AᵀA = Bᵀ P B with P = I − n nᵀ, Aᵀ r = Bᵀ (n × r).
    const Mat3 P = Mat3::Identity() - n * n.transpose();
    const Mat3 ph = hat(p);
    const Mat3 P_ph = P * ph;
    LinkNormalEquations& acc = local_.at(c.link);
    acc.H.topLeftCorner<3, 3>().noalias() -= s2 * (ph * P_ph);
    acc.H.topRightCorner<3, 3>().noalias() += s2 * (ph * P);
    acc.H.bottomRightCorner<3, 3>().noalias() += s2 * P;
    const Vec3 q = n.cross(r);
    acc.g.head<3>() += s2 * p.cross(q);
    acc.g.tail<3>() += s2 * q;
    acc.used = true;
  }
  for (int k = 0; k < local_.num_links(); ++k) {
    LinkNormalEquations& acc = local_.at(k);
    if (!acc.used) continue;
    acc.H.bottomLeftCorner<3, 3>() = acc.H.topRightCorner<3, 3>().transpose();
    system.add(k, acc.H, acc.g);
  }
}

PoseSolver::PoseSolver(const Mechanism& model)
    : model_(model), n_(model.num_joints()), data_(make_chain_data(model)),
      candidate_data_(data_) {
  const int dim = 6 + n_;
  const int rows = constraint_rows(model_);
  candidate_.theta = VecX::Zero(n_);
  links_.reset(model_.num_links());
  ray_blocks_.push_back(&rays_);
  H_.resize(dim, dim);
  g_.resize(dim);
  C_.resize(rows, dim);
  c_.resize(rows);
  A_.resize(dim, dim);
  scaled_.resize(dim, dim);
  eigen_ = Eigen::SelfAdjointEigenSolver<MatX>(dim);
  delta_.resize(dim);
  delta_full_.resize(dim);
}

double PoseSolver::cost(const SolverOptions& options, const std::vector<ResidualBlock*>& blocks,
                        const ChainData& data, bool soft_constraints, bool at_iterate) {
  double total = 0.0;
  for (ResidualBlock* b : blocks)
    if (b) total += b->evaluate(data, at_iterate);
  if (soft_constraints && !model_.constraints.empty()) {
    constraint_residual(model_, data, c_);
    const double w = options.constraint_weight;
    total += w * w * c_.squaredNorm();
  }
  return total;
}

void PoseSolver::build_normal_equations(const SolverOptions& options, const std::vector<ResidualBlock*>& blocks,
                                        bool soft_constraints) {
  links_.reset(model_.num_links());
  for (ResidualBlock* b : blocks)
    if (b) b->linearize(data_, links_);
  H_.setZero();
  g_.setZero();
  for (int k = 0; k < model_.num_links(); ++k) {
    const LinkNormalEquations& acc = links_.link(k);
    if (!acc.used) continue;
    // H += Sᵀ H_k S, g += Sᵀ g_k with S = [I6 | ξ_j,world for j on the path].
    H_.topLeftCorner<6, 6>() += acc.H;
    g_.head<6>() += acc.g;
    const std::vector<int>& path = data_.path_joints[k];
    for (std::size_t a = 0; a < path.size(); ++a) {
      const int ja = path[a];
      const Vec6 H_xi = acc.H * data_.xi_world[ja];
      H_.block<6, 1>(0, 6 + ja) += H_xi;
      g_[6 + ja] += data_.xi_world[ja].dot(acc.g);
      for (std::size_t b = 0; b <= a; ++b) {
        const int jb = path[b];
        H_(6 + jb, 6 + ja) += data_.xi_world[jb].dot(H_xi);
      }
    }
  }
  // Mirror the upper triangle (the loops above fill rows ≤ columns).
  for (int col = 0; col < H_.cols(); ++col) {
    for (int row = col + 1; row < H_.rows(); ++row) H_(row, col) = H_(col, row);
  }
  if (soft_constraints && !model_.constraints.empty()) {
    constraint_residual(model_, data_, c_);
    constraint_jacobian(model_, data_, C_);
    const double w2 = options.constraint_weight * options.constraint_weight;
    H_.noalias() += w2 * C_.transpose() * C_;
    g_.noalias() += w2 * C_.transpose() * c_;
  }
}

bool PoseSolver::rank_deficient(const Eigen::Ref<const MatX>& H) {
  // Jacobi scaling makes the check unit-free (rad and m columns): with
  // D = diag(H)^-1/2, D H D has a unit diagonal and eigenvalues in [0, m].
  const Eigen::Index m = H.rows();
  const double max_diag = H.diagonal().maxCoeff();
  if (!(max_diag > 0.0)) return true;
  for (Eigen::Index i = 0; i < m; ++i) {
    if (!(H(i, i) > 1e-14 * max_diag)) return true;  // a direction no row touches
  }
  // Scratch of the solver's size: after the first solve of a given size nothing is allocated.
  if (scaled_.rows() != m) scaled_.resize(m, m);
  for (Eigen::Index j = 0; j < m; ++j)
    for (Eigen::Index i = 0; i < m; ++i) scaled_(i, j) = H(i, j) / std::sqrt(H(i, i) * H(j, j));
  eigen_.compute(scaled_, Eigen::EigenvaluesOnly);
  if (eigen_.info() != Eigen::Success) return true;
  return eigen_.eigenvalues().minCoeff() <= 1e-12 * eigen_.eigenvalues().maxCoeff();
}

void PoseSolver::apply_step(const State& from, const VecX& delta_active, int offset,
                            State& to) const {
  if (offset == 0) {
    to.T_world_base = nearest_rigid(exp_se3(delta_active.head<6>()) * from.T_world_base);
    to.theta = from.theta + delta_active.tail(n_);
  } else {
    to.T_world_base = from.T_world_base;
    to.theta = from.theta + delta_active.head(n_);
  }
}

bool PoseSolver::restore_constraints(const SolverOptions& options, State& state, ChainData& data) {
  if (model_.constraints.empty()) return true;
  const int offset = options.fix_base ? 6 : 0;
  for (int it = 0; it < options.max_restoration_iterations; ++it) {
    forward_kinematics(model_, state, data);
    if (constraint_deviation(model_, data) <= options.hard_tolerance_m) return true;
    constraint_residual(model_, data, c_);
    constraint_jacobian(model_, data, C_);
    const Eigen::CompleteOrthogonalDecomposition<MatX> cod(C_.rightCols(6 + n_ - offset));
    const VecX step = -cod.solve(c_);
    const double norm0 = c_.norm();
    const State start = state;
    double scale = 1.0;
    bool improved = false;
    for (int h = 0; h < 30 && !improved; ++h, scale *= 0.5) {
      apply_step(start, VecX(scale * step), offset, state);
      forward_kinematics(model_, state, data);
      constraint_residual(model_, data, c_);
      improved = c_.norm() < norm0;
    }
    if (!improved) {
      state = start;
      forward_kinematics(model_, state, data);
      return false;
    }
  }
  forward_kinematics(model_, state, data);
  return constraint_deviation(model_, data) <= options.hard_tolerance_m;
}

SolverSummary PoseSolver::solve(const SolverOptions& options,
                                const std::vector<Correspondence>& corrs, State& state) {
  rays_.set(model_, &corrs, options.robust_loss, options.robust_scale_m);
  SolverSummary summary = solve(options, ray_blocks_, state);
  rays_.set(model_, nullptr, options.robust_loss, options.robust_scale_m);
  return summary;
}

SolverSummary PoseSolver::solve(const SolverOptions& options, const std::vector<ResidualBlock*>& blocks,
                                State& state) {
  std::string why;
  if (!options.is_valid(&why)) throw InputError("solve_pose: " + why);
  if (state.theta.size() != n_) {
    throw std::logic_error("solve_pose: state.theta has " + std::to_string(state.theta.size()) +
                           " values, mechanism '" + model_.name + "' has " + std::to_string(n_) + " joints");
  }
  SolverSummary summary;
  int rows = 0;
  for (const ResidualBlock* b : blocks) rows += b ? b->num_rows() : 0;
  summary.num_residual_rows = rows;
  for (const ResidualBlock* b : blocks)
    if (dynamic_cast<const PointOnRayBlock*>(b)) summary.num_correspondences += b->num_rows() / 3;
  const State start = state;
  // A non-finite start, residual or step leaves the start state and says so.
  const auto non_finite = [&](const std::string& what) {
    state = start;
    summary.termination_type = TerminationType::kNonFinite;
    summary.termination = what;
    summary.usable = false;
    summary.converged = false;
    return summary;
  };
  if (!state.theta.allFinite() || !state.T_world_base.matrix().allFinite())
    return non_finite("the start state has non-finite values");
  const bool has_constraints =
      options.constraint_mode != ConstraintMode::kOff && !model_.constraints.empty();
  const bool soft = options.constraint_mode == ConstraintMode::kSoft && has_constraints;
  const bool hard = options.constraint_mode == ConstraintMode::kHard && has_constraints;
  const int offset = options.fix_base ? 6 : 0;
  const int m = 6 + n_ - offset;

  if (rows == 0) {
    forward_kinematics(model_, state, data_);
    if (!has_constraints) {
      summary.termination_type = TerminationType::kNothingToSolve;
      summary.termination = "no correspondences and no constraint rows: state unchanged";
    } else {
      summary.initial_cost = cost(options, blocks, data_, soft, false);
      const bool ok = restore_constraints(options, state, data_);
      summary.termination_type = TerminationType::kConstraintsOnly;
      summary.converged = ok;
      summary.usable = ok;
      summary.termination = ok ? "no correspondences: the constraints were restored only"
                               : "no correspondences: the constraint restoration stalled";
      summary.final_cost = cost(options, blocks, data_, soft, false);
    }
    summary.constraint_deviation_m = constraint_deviation(model_, data_);
    return summary;
  }

  bool restored = true;
  if (hard) restored = restore_constraints(options, state, data_);
  forward_kinematics(model_, state, data_);
  double current = cost(options, blocks, data_, soft, true);
  if (!std::isfinite(current)) {
    std::string what = "the cost at the start state is non-finite";
    for (const ResidualBlock* b : blocks)
      if (b && !b->non_finite_input().empty()) {
        what += ": " + b->non_finite_input() + " is non-finite";
        break;
      }
    return non_finite(what);
  }
  summary.initial_cost = current;
  double lambda = options.lm_initial_lambda;
  summary.termination_type = TerminationType::kMaxIterations;
  summary.termination = "max_iterations reached";
  if (!restored) {
    summary.termination_type = TerminationType::kNoProgress;
    summary.termination = "hard mode: the start state could not be brought onto the constraints";
  }

  Eigen::JacobiSVD<MatX> svd;
  MatX Z, Hz;
  VecX delta0, gz, y;
  bool undetermined = false;  // the rows leave a direction of χ free (checked at the start)
  while (restored && summary.iterations < options.max_iterations) {
    ++summary.iterations;
    build_normal_equations(options, blocks, soft);
    auto H_a = H_.bottomRightCorner(m, m);
    auto g_a = g_.tail(m);
    auto delta = delta_.head(m);
    if (!H_a.allFinite() || !g_a.allFinite()) {
      non_finite("the normal equations are non-finite");
      break;
    }
    if (hard) {
      constraint_residual(model_, data_, c_);
      constraint_jacobian(model_, data_, C_);
      svd.compute(C_.rightCols(m), Eigen::ComputeFullU | Eigen::ComputeFullV);
      svd.setThreshold(1e-9);
      const int rank = static_cast<int>(svd.rank());
      Z = svd.matrixV().rightCols(m - rank);
      delta0 = -svd.solve(c_);
      Hz.noalias() = Z.transpose() * H_a * Z;
      if (summary.iterations == 1) undetermined = Hz.rows() > 0 && rank_deficient(Hz);
      gz.noalias() = Z.transpose() * (g_a + H_a * delta0);
      add_damping(Hz, lambda);
      y = -Hz.ldlt().solve(gz);
      delta = delta0 + Z * y;
    } else {
      if (summary.iterations == 1) undetermined = rank_deficient(H_a);
      A_.topLeftCorner(m, m) = H_a;
      add_damping(A_.topLeftCorner(m, m), lambda);
      delta = -A_.topLeftCorner(m, m).ldlt().solve(g_a);
    }
    if (!delta.allFinite()) {
      non_finite("the linear system gave a non-finite step");
      break;
    }
    const double step_max = delta.cwiseAbs().maxCoeff();
    apply_step(state, delta_.head(m), offset, candidate_);
    bool feasible = true;
    if (hard) feasible = restore_constraints(options, candidate_, candidate_data_);
    forward_kinematics(model_, candidate_, candidate_data_);
    const double next = feasible ? cost(options, blocks, candidate_data_, soft, false)
                                 : std::numeric_limits<double>::infinity();
    if (next < current) {
      ++summary.accepted_steps;
      const double decrease = current - next;
      std::swap(state, candidate_);
      std::swap(data_, candidate_data_);
      current = cost(options, blocks, data_, soft, true);  // refresh the IRLS weights
      lambda = std::max(lambda * 0.1, 1e-12);
      if (decrease <= options.function_tolerance * next || step_max <= options.step_tolerance) {
        summary.termination_type = TerminationType::kConverged;
        summary.termination = decrease <= options.function_tolerance * next
                                  ? "function_tolerance reached"
                                  : "step_tolerance reached";
        break;
      }
    } else {
      if (step_max <= options.step_tolerance) {
        summary.termination_type = TerminationType::kConverged;
        summary.termination = "step_tolerance reached (the remaining step does not lower the cost)";
        break;
      }
      lambda = lambda > 0.0 ? lambda * 10.0 : 1e-9;
      if (lambda > options.lm_max_lambda) {
        summary.termination_type = TerminationType::kNoProgress;
        summary.termination = "no step lowers the cost (lambda beyond lm_max_lambda)";
        break;
      }
    }
  }
  forward_kinematics(model_, state, data_);
  summary.converged = summary.termination_type == TerminationType::kConverged;
  summary.usable = restored && summary.termination_type != TerminationType::kNonFinite &&
                   state.theta.allFinite() && state.T_world_base.matrix().allFinite();
  // The damped steps held the undetermined directions at their start values:
  // the state is usable, but the data did not determine all of it.
  if (undetermined && summary.termination_type != TerminationType::kNonFinite) {
    summary.termination_type = TerminationType::kRankDeficient;
    summary.termination = "the rows do not determine every direction of the state (singular normal matrix at the "
                          "start); the damped steps held those at the start: " + summary.termination;
  }
  summary.final_cost = cost(options, blocks, data_, soft, false);
  summary.final_lambda = lambda;
  summary.constraint_deviation_m = constraint_deviation(model_, data_);
  return summary;
}

SolverSummary solve_pose(const SolverOptions& options, const Mechanism& model,
                         const std::vector<Correspondence>& correspondences, State& state) {
  PoseSolver solver(model);
  return solver.solve(options, correspondences, state);
}

}  // namespace lct
