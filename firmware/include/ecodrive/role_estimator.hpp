#pragma once
// Estimation of the cut-in vehicle's intention (section "Estimation of Cut-in Vehicle's
// Intention"): Bayesian filter over the latent role sigma in {leader, follower}
// (eqn role_prop_update) with the Gaussian likelihood of the one-step residual
// (eqn prediction_residue) on the cut-in state [s, v, l] with diagonal covariance W.
//
// Kept in the log domain. Floor: after every update each role's probability is raised to at
// least EstimatorParams::probability_floor (the other role takes the remainder), so the log-odds
// stay within +-log((1 - floor) / floor) (about +-13.8 for 1e-6): no role is ruled out forever and
// a wrong belief is undone by a bounded amount of evidence.

#include <cstdint>

#include "ecodrive/game/game.hpp"
#include "ecodrive/params.hpp"
#include "ecodrive/vehicle.hpp"

namespace ecodrive {

/// Outcome of an estimator call.
enum class EstimatorStatus : std::uint8_t {
  kOk = 0,             ///< belief updated
  kInvalidParams = 1,  ///< W not positive/finite, floor outside (0, 0.5), prior outside [0, 1]
  kInvalidInput = 2,   ///< non-finite observation or prediction (belief left unchanged)
};

/// Posterior P(sigma | xi(t)) of the cut-in's role, as normalised log-probabilities.
struct RoleBelief {
  double log_p[2] = {-0.6931471805599453, -0.6931471805599453};  ///< indexed by role_index()
  int updates = 0;  ///< number of successful updates since the last reset
};

/// Reset the belief to the prior P(leader) = prior_leader (floored like an update).
EstimatorStatus belief_reset(RoleBelief& b, const EstimatorParams& p);

/// Log-likelihood log N(r, 0, W) of a residual r = observed - predicted, without the constant
/// term common to both roles (eqn role_prop_update's likelihood).
double residual_log_likelihood(const EstimatorParams& p, const VehicleState& observed,
                               const VehicleState& predicted);

/// Bayes update (eqn role_prop_update) with the observed cut-in state x(t) and, per role, the
/// state predicted from x(t-1) with that role's held action (eqn prediction_residue).
EstimatorStatus belief_update(RoleBelief& b, const EstimatorParams& p, const VehicleState& observed,
                              const VehicleState predicted[2]);

/// P(sigma = r | xi(t)).
double probability(const RoleBelief& b, game::Role r);

}  // namespace ecodrive
