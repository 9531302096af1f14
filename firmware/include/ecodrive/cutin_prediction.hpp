#pragma once
// Prediction of the preceding vehicle that accounts for the cut-in vehicle (section "Prediction
// on Preceding Vehicles that Accounts for Cut-in Vehicles"): the role-conditioned trajectories of
// the cut-in vehicle (eqn cut_in_prediction_prob), the crossing step (eqn crossing_step), the set
// Sigma (eqn subset_roles), the fused prediction (eqn fused_prediction) and the chance-constraint
// choice of which roles' safety rows the MPC keeps (eta of eqn mpc_discrete).

#include "ecodrive/controller.hpp"
#include "ecodrive/game/game.hpp"
#include "ecodrive/mpc.hpp"
#include "ecodrive/params.hpp"

namespace ecodrive {

/// Index of the potential cut-in vehicle among `objects`: the valid object whose cut-in is not
/// finished (|dl| >= delta_l, section Simulation Setup) in the ego lane or an adjacent one (|dl| <= 1.5 W_lane),
/// within [-look_behind, look_ahead] of the ego, that is approaching a vehicle ahead in its own
/// lane (gap <= blocked_gap: the motivation to cut in of figure fig:setup), nearest in s; -1 if none.
int find_cutin_candidate(const ModelParams& p, const VehicleState& ego, const TrackedObject* objects, int n);

/// Cut-in trajectory for one role on the MPC grid (eqn cut_in_prediction_prob): from the
/// current state x0, the role's game sequence solved `elapsed_s` ago, each 1 s action held for
/// the rest of its game step (the last action held beyond the game horizon). out[0..N].
void predict_role_trajectory(const ModelParams& p, const game::GameSolution& sol, game::Role role,
                             const VehicleState& x0, double elapsed_s, VehicleState* out);

/// Crossing step (eqn crossing_step): first k in 1..N with |l_c(k) - l_0| <= W_lane / 2; -1 if
/// the predicted cut-in vehicle never crosses the lane boundary within the horizon.
int crossing_step(const Geometry& g, const VehicleState* cut, double ego_l);

/// Membership of a role in Sigma (eqn subset_roles): the cut-in vehicle is at least delta_s
/// ahead of the ego's no-cut-in plan at some step k >= k_cross.
bool cuts_in_front(const VehicleState* cut, const double* ego_s_nocutin, int k_cross, double delta_s);

/// Fused prediction of the preceding vehicle (eqn fused_prediction): the current predecessor
/// before the crossing step, the cut-in vehicle from it on.
void fuse_prediction(const PredecessorPrediction& nocutin, const VehicleState* cut, int k_cross,
                     PredecessorPrediction& out);

/// Chance constraint (eqn mpc_discrete, eta): keep the safety rows of every role except the least
/// likely ones whose total probability stays <= eta. enforce[i] is set for i < count.
void select_enforced_roles(const double* probability, int count, double eta, bool* enforce);

}  // namespace ecodrive
