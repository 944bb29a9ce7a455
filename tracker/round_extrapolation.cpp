#include "tracker/round_extrapolation.hpp"

#include "core/se3.hpp"

namespace lct {

bool extrapolate_rounds(const State& from, double motion, double last_motion, const VecX& last_step,
                        double max_ratio, VecX* step, State* state) {
  using namespace round_extrapolation;
  const Eigen::Index nj = state->theta.size();
  step->resize(nj + 6);
  step->head(nj) = state->theta - from.theta;
  // A base the solve left alone (fix_base) stays bit for bit: T·T⁻¹ is the
  // identity only to rounding, and its twist would be multiplied on.
  const bool base_moved = state->T_world_base.matrix() != from.T_world_base.matrix();
  if (base_moved) {
    step->tail<6>() = log_se3(state->T_world_base * from.T_world_base.inverse());
  } else {
    step->tail<6>().setZero();
  }
  if (last_step.size() != step->size() || !(last_motion > 0.0)) return false;
  const double rho = motion / last_motion;
  if (!(rho > kMinRatio && rho < max_ratio)) return false;
  const double norms = step->norm() * last_step.norm();
  if (!(norms > 0.0) || !(step->dot(last_step) / norms > kMinCosine)) return false;
  const double gain = rho / (1.0 - rho);
  state->theta += gain * step->head(nj);
  if (base_moved) state->T_world_base = exp_se3(Twist(gain * step->tail<6>())) * state->T_world_base;
  return true;
}

}  // namespace lct
