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
#include <string>
#include <vector>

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

  /// True when every field is in range; otherwise false and *why (if not
  /// null) names the field and the expected range.
  bool is_valid(std::string* why) const;
};

enum class TerminationType {
  kConverged,      ///< function or step tolerance reached
  kMaxIterations,  ///< max_iterations used up
  kNoProgress,     ///< no step lowers the cost (λ beyond lm_max_lambda)
  kNothingToSolve, ///< no correspondences and no constraint rows
  kConstraintsOnly ///< no correspondences: the constraints were restored only
};

struct SolverSummary {
  TerminationType termination_type = TerminationType::kNothingToSolve;
  std::string termination;      ///< human-readable reason
  bool converged = false;       ///< termination_type is kConverged or kConstraintsOnly with success
  int iterations = 0;           ///< LM iterations (accepted and rejected)
  int accepted_steps = 0;
  int num_correspondences = 0;
  double initial_cost = 0.0;    ///< cost at the start (hard: after the first restoration), m²
  double final_cost = 0.0;      ///< m²
  double final_lambda = 0.0;
  double constraint_deviation_m = 0.0;  ///< DESIGN.md definition, at the returned state

  /// One line, e.g. "converged: 6 iterations, cost 1.2e-06 -> 3.4e-09 m², constraint 1e-12 m".
  std::string brief_report() const;
};

/// Reusable solver for one mechanism: holds every buffer, so a soft or off
/// solve does not allocate per iteration (only a correspondence count above
/// all previous ones grows a buffer). Hard mode allocates in its SVD and
/// restoration steps (small matrices, constraint rows × (6 + n)).
class PoseSolver {
 public:
  /// Validates and copies the model (throws InputError).
  explicit PoseSolver(const Mechanism& model);

  /// Solve eq. 7 + 12 for `state` (in: the start, out: the solution).
  /// Throws InputError on invalid options, a state of the wrong size or with
  /// non-finite values, a correspondence with a bad link index, non-finite
  /// numbers, a non-unit ray direction or a negative weight.
  SolverSummary solve(const SolverOptions& options,
                      const std::vector<Correspondence>& correspondences, State& state);

  const Mechanism& model() const { return model_; }

 private:
  struct LinkAccumulator {
    Mat6 H;
    Vec6 g;
    bool used;
  };

  void check_inputs(const SolverOptions& options, const std::vector<Correspondence>& corrs,
                    const State& state) const;
  /// Cost at the configuration in `data` (FK done); fills robust weights when asked.
  double cost(const SolverOptions& options, const std::vector<Correspondence>& corrs,
              const ChainData& data, bool soft_constraints, bool update_weights);
  void build_normal_equations(const SolverOptions& options,
                              const std::vector<Correspondence>& corrs, bool soft_constraints);
  bool restore_constraints(const SolverOptions& options, State& state, ChainData& data);
  void apply_step(const State& from, const VecX& delta_active, int offset, State& to) const;

  Mechanism model_;
  int n_ = 0;
  ChainData data_;
  ChainData candidate_data_;
  State candidate_;
  std::vector<double> irls_weight_;
  std::vector<LinkAccumulator> links_;
  MatX H_;       // (6 + n)²
  VecX g_;       // 6 + n
  MatX C_;       // constraint rows × (6 + n)
  VecX c_;       // constraint rows
  MatX A_;       // active normal matrix with damping
  VecX delta_;   // active step
  VecX delta_full_;
};

/// Convenience wrapper: PoseSolver(model).solve(options, correspondences, state).
SolverSummary solve_pose(const SolverOptions& options, const Mechanism& model,
                         const std::vector<Correspondence>& correspondences, State& state);

}  // namespace lct
