#pragma once
/// Extrapolation over the outer rounds of a frame (TrackerOptions::
/// extrapolation_max_ratio). The rounds of a frame tracked from its
/// prediction creep: the level set starts from the model's render and its
/// shape prior pulls toward it, so each solve covers a part of what is
/// left, the next step about ρ times the last (0.6 on the 640×480
/// pantograph-free, BENCHMARKS.md "Real time"). For such a contraction the
/// steps still to come sum to the last one times ρ / (1 − ρ) (Aitken's Δ²
/// over the rounds): the state is moved on by that much, and the next round
/// checks the result.
#include "core/mechanism.hpp"
#include "core/types.hpp"

namespace lct {

/// One solve of the rounds: `from` its start, `state` its result, `motion`
/// the largest image motion of a model point between them, px. `step` gets
/// the solve's step (the joints, then the base's twist ξ with
/// T_new = exp(ξ) T_from). When there was a step before (`last_step`, of
/// image motion `last_motion` > 0; 0: none) and the new step is ρ = motion /
/// last_motion times it, with kMinRatio < ρ < max_ratio, in nearly the same
/// direction (cosine > kMinCosine), `state` moves on by ρ / (1 − ρ) steps
/// and the function returns true. A ratio near or above 1 is a drift along
/// a weakly seen direction, not a creep: extrapolating it (a ratio clamped
/// to 0.8 instead of refused) ran the 4-stage pantograph off in 6 frames.
bool extrapolate_rounds(const State& from, double motion, double last_motion, const VecX& last_step,
                        double max_ratio, VecX* step, State* state);

namespace round_extrapolation {
constexpr double kMinRatio = 0.2;   ///< below: nearly converged, nothing to gain
constexpr double kMinCosine = 0.9;  ///< of the two steps (joints in rad or m, base twist in rad and m)
}  // namespace round_extrapolation

}  // namespace lct
