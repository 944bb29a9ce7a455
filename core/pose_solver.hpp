#pragma once
/// The point-line pose solver of the whole chain (eq. 7 and 12 of the
/// reference paper): correspondences between model points and world rays
/// (Plücker lines) and the mechanism's constraint rows in one least-squares
/// system in χ = (δξ_base, δθ), iterated by Gauss-Newton with
/// Levenberg-Marquardt damping.
///
/// Rows and cost (DESIGN.md "Constraint weight"): correspondence i gives the
/// 3 rows √(w_i / N) (p_world × n − m) in metres, N the number of
/// correspondences, so their squared sum is a weighted mean; the constraint
/// rows (constraints.hpp) are multiplied by the constraint weight w. The cost
/// is the sum of squared rows (robust: Σ (w_i / N) ρ(|r_i|²) + w² |c|²).
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "core/error.hpp"
#include "core/kinematics.hpp"
#include "core/mechanism.hpp"
#include "core/plucker.hpp"
#include "core/types.hpp"

namespace lct {

/// A model point on a link that must lie on a world ray (eq. 5-7).
struct Correspondence {
  int link = 0;           ///< link index
  Vec3 p_link;            ///< the point in the link's frame (m)
  PluckerLine ray_world;  ///< the ray in world coordinates, unit n
  double weight = 1.0;    ///< ≥ 0; multiplies the squared residual
};

enum class ConstraintMode {
  kSoft,  ///< weighted constraint rows in the least squares (the paper)
  kHard,  ///< constraints held exactly: null-space steps + restoration
  kOff    ///< plain open chain (the paper's fig. 4 baseline)
};

enum class RobustLoss { kNone, kHuber, kTukey };

/// ρ'(s), the IRLS weight of a squared residual s under `loss` with scale k
/// (same unit as the residual): 1 for kNone; Huber 1 up to k, then k/√s;
/// Tukey (1 − s/k²)² up to k, then 0.
double robust_weight(RobustLoss loss, double s, double k);
/// ρ(s) itself, with ρ' = robust_weight: s for kNone; Huber s up to k², then
/// 2k√s − k²; Tukey k²/3 (1 − (1 − s/k²)³) up to k², then k²/3.
double robust_rho(RobustLoss loss, double s, double k);

/// Default constraint weight w (dimensionless: both kinds of rows are in m).
/// The constraint violation falls as 1/w² (tests/core/pose_solver_test.cpp):
/// on the slider-crank test mechanism with 1 mm of correspondence noise, 120
/// correspondences and the base fixed, w = 10 gives 8.2e-7 m, the default
/// w = 100 gives 8.3e-9 m and w = 1000 gives 8.3e-11 m; with w = 100 the soft
/// joint angles agree with the hard solution to < 2e-5 degrees.
inline constexpr double kDefaultConstraintWeight = 100.0;

struct SolverOptions {
  ConstraintMode constraint_mode = ConstraintMode::kSoft;
  /// w, multiplies the constraint rows in soft mode (dimensionless, > 0).
  double constraint_weight = kDefaultConstraintWeight;
  /// Hold the base pose fixed: χ = θ alone.
  bool fix_base = false;
  /// Gauss-Newton / LM iterations (accepted or rejected steps), ≥ 1.
  int max_iterations = 50;
  /// Initial LM damping λ, relative to the diagonal of the normal matrix (≥ 0).
  double lm_initial_lambda = 1e-6;
  /// λ above this ends the solve with "no progress" (> lm_initial_lambda).
  double lm_max_lambda = 1e10;
  /// Converged when an accepted step lowers the cost by less than this
  /// fraction of it (dimensionless).
  double function_tolerance = 1e-12;
  /// Converged when the largest step entry is below this (rad or m).
  double step_tolerance = 1e-10;
  /// Robust loss on each correspondence's distance |r_i| (m), by iteratively
  /// reweighted least squares.
  RobustLoss robust_loss = RobustLoss::kNone;
  /// Scale of the robust loss (m, > 0): Huber is quadratic below it, Tukey
  /// ignores correspondences beyond it.
  double robust_scale_m = 0.005;
  /// Hard mode: the constraint deviation the restoration reaches (m, > 0).
  double hard_tolerance_m = 1e-12;
  /// Hard mode: Newton iterations of one restoration (≥ 1).
  int max_restoration_iterations = 30;

  /// The first field out of range (key = the member's name), or nothing.
  std::optional<OptionError> check() const;
  /// True when check() finds nothing; otherwise false and *why (if not
  /// null) is "SolverOptions.<field> ...: expected ...".
  bool is_valid(std::string* why) const;
};

enum class TerminationType {
  kConverged,      ///< function or step tolerance reached
  kMaxIterations,  ///< max_iterations used up
  kNoProgress,     ///< no step lowers the cost (λ beyond lm_max_lambda)
  kNothingToSolve, ///< no residual rows and no constraint rows
  kConstraintsOnly,///< no residual rows: the constraints were restored only
  /// The rows leave some direction of χ undetermined (the Jacobi-scaled
  /// normal matrix at the start is singular, e.g. a joint no row sees with
  /// the constraints off); the damped steps held it at its start value.
  /// Usable; `converged` still says whether the rest converged.
  kRankDeficient,
  kNonFinite       ///< a non-finite start state, residual, cost or step: state unchanged
};

/// "converged", "max_iterations", "no_progress", "nothing_to_solve",
/// "constraints_only", "rank_deficient", "non_finite" (track.json's "termination").
const char* termination_name(TerminationType type);

struct SolverSummary {
  TerminationType termination_type = TerminationType::kNothingToSolve;
  std::string termination;      ///< human-readable reason
  bool converged = false;       ///< termination_type is kConverged or kConstraintsOnly with success
  int iterations = 0;           ///< LM iterations (accepted and rejected)
  int accepted_steps = 0;
  int num_correspondences = 0;  ///< point-on-ray correspondences of the solve
  int num_residual_rows = 0;    ///< rows of every residual block (3 per correspondence)
  double initial_cost = 0.0;    ///< cost at the start (hard: after the first restoration), m²
  double final_cost = 0.0;      ///< m²
  double final_lambda = 0.0;
  double constraint_deviation_m = 0.0;  ///< DESIGN.md definition, at the returned state

  /// Ceres' IsSolutionUsable(): the returned state is finite and the best
  /// the solver found (converged, iterations used up, no further decrease,
  /// rank-deficient). False for kNonFinite (the start state is returned),
  /// kNothingToSolve, and a constraint restoration that stalled (hard mode,
  /// or constraints only; the state is then partly restored).
  bool usable = false;

  /// One line, e.g. "converged: 6 iterations, cost 1.2e-06 -> 3.4e-09 m², constraint 1e-12 m".
  std::string brief_report() const;
};

/// Gauss-Newton normal equations of one link's residual rows r in the link's
/// world twist δξ = (δω, δv) (rotation first): a point p_world fixed to the
/// link moves by dp = δω × p + δv = [−p^  I] δξ. H = Σ JᵀJ (6 × 6,
/// symmetric, both triangles filled), g = Σ Jᵀr, for rows J = dr/dδξ.
struct LinkNormalEquations {
  Mat6 H = Mat6::Zero();
  Vec6 g = Vec6::Zero();
  bool used = false;  ///< some block added to this link since the last reset
};

/// The per-link normal equations that residual blocks add to; the solver
/// maps them to χ = (δξ_base, δθ) through the chain (H += Sᵀ H_k S).
class LinkSystem {
 public:
  /// Clears every link (allocates only when the link count grows).
  void reset(int num_links);
  int num_links() const { return static_cast<int>(links_.size()); }
  /// Adds H (full symmetric 6 × 6) and g of one link.
  void add(int link, const Mat6& H, const Vec6& g);
  /// Adds rows r (k of them) with Jacobian J = dr/dδξ (k × 6): H += JᵀJ, g += Jᵀr.
  template <int K>
  void add_rows(int link, const Eigen::Matrix<double, K, 6>& J, const Eigen::Matrix<double, K, 1>& r) {
    LinkNormalEquations& l = at(link);
    l.H.noalias() += J.transpose() * J;
    l.g.noalias() += J.transpose() * r;
    l.used = true;
  }
  const LinkNormalEquations& link(int k) const { return links_[static_cast<std::size_t>(k)]; }
  LinkNormalEquations& at(int link);

 private:
  std::vector<LinkNormalEquations> links_;
};

/// One source of residual rows of the chain solve (a modality's
/// observations, a prior, ...), beside the point-on-line constraint rows
/// (which the solver adds itself, soft / hard / off). The solver evaluates
/// it at every state it tries; a block holds its own scratch (IRLS weights).
/// Units: rows in metres (or scaled so that their squares are comparable
/// with the correspondence rows, whose squared sum is a mean, DESIGN.md).
class ResidualBlock {
 public:
  virtual ~ResidualBlock() = default;
  /// Residual rows the block contributes (0: it adds nothing).
  virtual int num_rows() const = 0;
  /// Cost Σ ρ(|r|²) of the block at the configuration in `data` (forward
  /// kinematics done). `at_iterate`: data is the solver's current iterate,
  /// not a trial step: refresh state-dependent weights (IRLS) there.
  /// Returns a non-finite value when a row is non-finite.
  virtual double evaluate(const ChainData& data, bool at_iterate) = 0;
  /// Adds the Gauss-Newton normal equations at the current iterate `data`
  /// (the last evaluate with at_iterate) to `system`.
  virtual void linearize(const ChainData& data, LinkSystem& system) = 0;
  /// Names the block's first non-finite input ("correspondences[2].p_link"),
  /// or "" (for the kNonFinite message).
  virtual std::string non_finite_input() const { return ""; }
};

/// The point-on-ray rows of eq. 7 as a block: correspondence i gives the 3
/// rows √(w_i ρ'_i / N) (p_world × n − m), N the number of correspondences
/// (their squared sum is a weighted mean), ρ the solver options' robust loss.
/// Holds a pointer to the correspondences: keep them alive and unchanged
/// while the block is used.
class PointOnRayBlock final : public ResidualBlock {
 public:
  PointOnRayBlock() = default;
  /// Throws std::logic_error for a bad link index, a non-unit ray or a
  /// negative weight (the caller built them wrongly); a non-finite number is
  /// data, reported by the solve (kNonFinite, non_finite_input()).
  void set(const Mechanism& model, const std::vector<Correspondence>* correspondences, RobustLoss loss,
           double robust_scale_m);
  int num_rows() const override { return corrs_ ? 3 * static_cast<int>(corrs_->size()) : 0; }
  double evaluate(const ChainData& data, bool at_iterate) override;
  void linearize(const ChainData& data, LinkSystem& system) override;
  std::string non_finite_input() const override { return non_finite_; }

 private:
  const std::vector<Correspondence>* corrs_ = nullptr;
  std::string non_finite_;  ///< set() found this input non-finite ("" none)
  RobustLoss loss_ = RobustLoss::kNone;
  double scale_m_ = 0.005;
  std::vector<double> irls_weight_;
  LinkSystem local_;  ///< this block's own sums (H filled in three blocks, mirrored once)
};

/// Reusable solver for one mechanism: holds every buffer, so a soft or off
/// solve does not allocate per iteration (only a correspondence count above
/// all previous ones grows a buffer). Hard mode allocates in its SVD and
/// restoration steps (small matrices, constraint rows × (6 + n)).
class PoseSolver {
 public:
  /// Validates and copies the model (throws InputError).
  explicit PoseSolver(const Mechanism& model);

  /// Solve eq. 7 + 12 for `state` (in: the start, out: the solution) with
  /// the point-on-ray rows of `correspondences` alone.
  SolverSummary solve(const SolverOptions& options,
                      const std::vector<Correspondence>& correspondences, State& state);

  /// Solve the residual blocks (in this order; null entries are skipped)
  /// with the mechanism's constraint rows (options.constraint_mode) for
  /// `state`. Throws InputError on invalid options; std::logic_error on a
  /// state of the wrong size (a programming error). A non-finite start
  /// state, residual or step is reported as kNonFinite (state unchanged),
  /// a singular undamped normal matrix at the start as kRankDeficient.
  SolverSummary solve(const SolverOptions& options, const std::vector<ResidualBlock*>& blocks, State& state);

  const Mechanism& model() const { return model_; }

 private:
  /// Cost at the configuration in `data` (FK done).
  double cost(const SolverOptions& options, const std::vector<ResidualBlock*>& blocks, const ChainData& data,
              bool soft_constraints, bool at_iterate);
  void build_normal_equations(const SolverOptions& options, const std::vector<ResidualBlock*>& blocks,
                              bool soft_constraints);
  /// True when the m × m active normal matrix (scaled to a unit diagonal) is numerically singular.
  bool rank_deficient(const Eigen::Ref<const MatX>& H_active);
  bool restore_constraints(const SolverOptions& options, State& state, ChainData& data);
  void apply_step(const State& from, const VecX& delta_active, int offset, State& to) const;

  Mechanism model_;
  int n_ = 0;
  ChainData data_;
  ChainData candidate_data_;
  State candidate_;
  LinkSystem links_;
  PointOnRayBlock rays_;          ///< the block of solve(options, correspondences, state)
  std::vector<ResidualBlock*> ray_blocks_;
  MatX H_;       // (6 + n)²
  VecX g_;       // 6 + n
  MatX C_;       // constraint rows × (6 + n)
  VecX c_;       // constraint rows
  MatX A_;       // active normal matrix with damping
  MatX scaled_;  // rank check scratch
  Eigen::SelfAdjointEigenSolver<MatX> eigen_;
  VecX delta_;   // active step
  VecX delta_full_;
};

/// Convenience wrapper: PoseSolver(model).solve(options, correspondences, state).
SolverSummary solve_pose(const SolverOptions& options, const Mechanism& model,
                         const std::vector<Correspondence>& correspondences, State& state);

}  // namespace lct
