// Role estimator of the cut-in vehicle (eqns role_prop_update, prediction_residue).
#include "ecodrive/role_estimator.hpp"

#include <cmath>

namespace ecodrive {

namespace {

bool finite_state(const VehicleState& x) {
  return std::isfinite(x.s) && std::isfinite(x.v) && std::isfinite(x.l);
}

bool params_ok(const EstimatorParams& p) {
  bool ok = std::isfinite(p.probability_floor) && p.probability_floor > 0.0 && p.probability_floor < 0.5;
  ok = ok && std::isfinite(p.prior_leader) && p.prior_leader >= 0.0 && p.prior_leader <= 1.0;
  for (int i = 0; i < 3; ++i) { ok = ok && std::isfinite(p.w_diag[i]) && p.w_diag[i] > 0.0; }
  return ok;
}

/// Store P(leader) = p_leader, floored to [floor, 1 - floor], as log-probabilities.
void store(RoleBelief& b, double p_leader, double floor) {
  double pl = p_leader;
  if (pl < floor) { pl = floor; }
  if (pl > 1.0 - floor) { pl = 1.0 - floor; }
  b.log_p[game::role_index(game::Role::kLeader)] = std::log(pl);
  // log(1 - pl), not log1p: newlib and glibc log1p differ by 1 ulp on some arguments, which
  // would break bit-equality of the ECU image with the host (docs/target.md).
  b.log_p[game::role_index(game::Role::kFollower)] = std::log(1.0 - pl);
}

}  // namespace

EstimatorStatus belief_reset(RoleBelief& b, const EstimatorParams& p) {
  if (!params_ok(p)) { return EstimatorStatus::kInvalidParams; }
  store(b, p.prior_leader, p.probability_floor);
  b.updates = 0;
  return EstimatorStatus::kOk;
}

double residual_log_likelihood(const EstimatorParams& p, const VehicleState& observed,
                               const VehicleState& predicted) {
  const double r[3] = {observed.s - predicted.s, observed.v - predicted.v, observed.l - predicted.l};
  double ll = 0.0;
  for (int i = 0; i < 3; ++i) { ll -= 0.5 * r[i] * r[i] / p.w_diag[i]; }
  return ll;
}

EstimatorStatus belief_update(RoleBelief& b, const EstimatorParams& p, const VehicleState& observed,
                              const VehicleState predicted[2]) {
  if (!params_ok(p)) { return EstimatorStatus::kInvalidParams; }
  if (predicted == nullptr || !finite_state(observed) || !finite_state(predicted[0]) ||
      !finite_state(predicted[1])) {
    return EstimatorStatus::kInvalidInput;
  }
  const int il = game::role_index(game::Role::kLeader);
  const int jf = game::role_index(game::Role::kFollower);
  const double a = b.log_p[il] + residual_log_likelihood(p, observed, predicted[il]);
  const double c = b.log_p[jf] + residual_log_likelihood(p, observed, predicted[jf]);
  // P(leader) = 1 / (1 + exp(c - a)), evaluated without overflow.
  const double d = c - a;
  double pl = 0.0;
  if (d > 0.0) {
    const double e = std::exp(-d);
    pl = e / (1.0 + e);
  } else {
    pl = 1.0 / (1.0 + std::exp(d));
  }
  store(b, pl, p.probability_floor);
  ++b.updates;
  return EstimatorStatus::kOk;
}

double probability(const RoleBelief& b, game::Role r) {
  const int i = game::role_index(r);
  if (i < 0 || i > 1) { return 0.0; }
  return std::exp(b.log_p[i]);
}

}  // namespace ecodrive
