#pragma once
// The 10 Hz control step of the ego vehicle (Algorithm alg:eco_driving) and its two baselines:
// OVM (eqn OVM) and the eco-driving MPC that ignores cut-in vehicles. One static Controller value
// holds every workspace; controller_step() reads the observed traffic and returns the command.

#include <cstdint>

#include "ecodrive/game/game.hpp"
#include "ecodrive/game/mirror.hpp"
#include "ecodrive/mpc.hpp"
#include "ecodrive/object_motion.hpp"
#include "ecodrive/params.hpp"
#include "ecodrive/role_estimator.hpp"
#include "ecodrive/safety_envelope.hpp"
#include "ecodrive/vehicle.hpp"

namespace ecodrive {

/// Which controller drives the ego.
enum class ControllerKind : std::uint8_t {
  kOvm = 0,          ///< optimal velocity model baseline (eqn OVM)
  kEcoBaseline = 1,  ///< eco-driving MPC on the current predecessor only
  kCutinAware = 2,   ///< Algorithm alg:eco_driving (game-based prediction of the cut-in vehicle)
};

/// What the command came from (reported on CAN).
enum class ControlMode : std::uint8_t {
  kOvm = 0,             ///< OVM baseline
  kEcoNoCutin = 1,      ///< MPC with the current predecessor (Sigma empty or baseline)
  kEcoCutin = 2,        ///< MPC with the fused cut-in prediction (Sigma not empty)
  kFallback = 3,        ///< QP failed: shifted previous plan or gentle braking
  kSafetyOverride = 4,  ///< the safety envelope replaced the command by the braking it requires
};

/// Static configuration of the controller.
struct ControllerConfig {
  ModelParams params = paper_fit();
  ControllerKind kind = ControllerKind::kEcoBaseline;
  int mpc_delay_steps = 6;  ///< q the MPC assumes (0 for "delay not considered")
};

/// One tracked object as the controller sees it (absolute positions in the ego's road frame).
struct TrackedObject {
  VehicleState x{};
  std::uint8_t id = 0;
  bool valid = false;
};

/// Inputs of one control step.
struct ControllerInput {
  double t_s = 0.0;                    ///< time since start [s]
  VehicleState ego{};                  ///< ego state [s, v, l]
  TrackedObject objects[kMaxObjects];  ///< other vehicles
  int n_objects = 0;
};

/// Outputs of one control step.
struct ControllerOutput {
  double accel_command = 0.0;       ///< a_d(t)
  double powertrain_command = 0.0;  ///< u_s(t) = rho(v) + a_d(t) (eqn ucomp_ftil)
  ControlMode mode = ControlMode::kOvm;
  double p_leader = 0.5;         ///< P(cut-in vehicle is the leader) (eqn role_prop_update)
  double p_stays = 0.0;          ///< P(cut-in vehicle keeps its lane) (third hypothesis, docs/cutin.md)
  bool cutin_predicted = false;  ///< Sigma not empty and P(Sigma) > eta: the cut-in solve runs (docs/cutin.md)
  std::uint8_t sigma_mask = 0;   ///< bit 0: leader in Sigma, bit 1: follower in Sigma
  int predecessor_id = -1;       ///< id of the current predecessor, -1 if none
  int cutin_id = -1;             ///< id of the potential cut-in vehicle, -1 if none
  qp::Result qp_nocutin{};       ///< first MPC solve (Algorithm line 3)
  qp::Result qp_cutin{};         ///< second MPC solve (Algorithm line 10), if run
  MpcFallback fallback = MpcFallback::kNone;
  double controller_accel = 0.0;  ///< a_d the controller chose before the safety envelope
  EnvelopeResult envelope{};      ///< the safety envelope's check of this step
  bool graded = false;  ///< envelope holds, nobody watched brakes: MPC margin deficits closed gently (docs/mpc.md)
  bool game_deferred = false;         ///< a due game slice was moved to the next step (step budget)
  int game_slice_units = 0;           ///< work units of the game slice run in this step (0: none; <= kGameSliceUnits)
  int game_age_steps = -1;            ///< steps since the scene of the game solution in use was observed (-1: none)
  bool second_solve_yielded = false;  ///< the cut-in solve was not optimal: the first solve's command kept
};

/// Estimator updates a running game solve may hold back (two game periods at 0.1 s): beyond that
/// the update uses the solution in use (docs/game.md, "Time-sliced solve").
inline constexpr int kMaxHeldUpdates = 10;

/// One held-back estimator update: the candidate's state at a step and at the step after it.
struct HeldUpdate {
  VehicleState previous{};  ///< state the prediction starts from
  VehicleState observed{};  ///< state observed one step later
};

/// What the controller tracks about the potential cut-in vehicle between steps.
struct CutinTracker {
  int id = -1;                                    ///< tracked id of the candidate, -1 if none
  game::Side side = game::Side::kLeft;            ///< the lane it comes from (the game is mirrored for kRight)
  VehicleState previous{};                        ///< its state at the previous step
  bool have_previous = false;                     ///< previous is from the step before this one
  RoleBelief belief{};                            ///< P(sigma | xi(t)) (eqn role_prop_update)
  game::GameSolution game{};                      ///< newest finished 2 Hz game solve (in the game's frame)
  double game_time_s = 0.0;                       ///< when the scene of `game` was observed
  std::uint32_t game_step = 0;                    ///< control step of that scene (Controller::step)
  game::GameJob job{};                            ///< the running time-sliced solve (one slice per step)
  double job_time_s = 0.0;                        ///< when the scene of `job` was observed
  std::uint32_t job_step = 0;                     ///< control step of that scene
  VehicleState trajectory[2][kMpcHorizon + 1]{};  ///< predicted cut-in states per role
  int k_cross[2] = {-1, -1};                      ///< crossing step per role (eqn crossing_step)
  bool game_pending = false;   ///< a release is due but waits (step budget, or a solve still running)
  double still_since_s = 0.0;  ///< since when it has kept to its own lane's centre (docs/cutin.md)
  /// Estimator updates of the steps after a release whose solve was still running: the cut-in
  /// vehicle then follows the released game, so they are applied with its solution when it arrives.
  HeldUpdate held[kMaxHeldUpdates]{};
  int n_held = 0;  ///< valid entries of held
};

/// The controller's state across steps: configuration, MPC workspace, delay history.
struct Controller {
  ControllerConfig config{};
  MpcController mpc{};
  DelayLine<kMaxDelaySteps> past_accel{};        ///< a_d(t-q..t-1) as applied, for the MPC's q (eqn mpc_discrete)
  DelayLine<kMaxDelaySteps> powertrain_accel{};  ///< the same over the real powertrain delay, for the envelope
  MotionTracker motion{};                        ///< observation histories of the objects (object_motion.hpp)
  ObjectMotion motion_now[kMaxObjects]{};        ///< scratch: motion estimates of this step's objects
  int intruders[kMaxIntruders] = {-1, -1};       ///< scratch: objects entering the ego lane this step
  EnvelopeWorkspace envelope_ws{};               ///< scratch of the safety envelope
  std::uint32_t safety_overrides = 0;            ///< steps whose command the envelope replaced
  std::uint32_t step = 0;                        ///< control steps since controller_init (2 Hz game grid)
  MpcTargets targets{};                          ///< scratch: predecessor predictions of this step
  MpcEgo mpc_ego{};                              ///< scratch: ego state and delay history of this step
  MpcOutput plan_nocutin{};                      ///< plan of the no-cut-in solve (Algorithm line 3)
  MpcOutput plan_cutin{};                        ///< plan of the cut-in solve (Algorithm line 10)
  CutinTracker cutin{};                          ///< cut-in candidate, role belief, game solution
  game::GameWorkspace game_ws{};                 ///< workspace of the leader-follower game
  bool cutin_suspended = false;                  ///< run kCutinAware as the baseline (controller_suspend_cutin)
  int qp_pool = 0;                               ///< QP iterations this step may use (step_budget.hpp)
  bool ready = false;
};

/// Configure the controller (assembles and factors the MPC QP). False on invalid configuration.
bool controller_init(Controller& c, const ControllerConfig& config);

/// One 10 Hz step (Algorithm alg:eco_driving for kCutinAware; its lines 2, 3 and 12 for the baseline).
void controller_step(Controller& c, const ControllerInput& in, ControllerOutput& out);

/// Suspend or resume the cut-in handling of a kCutinAware controller: while suspended it runs as
/// the eco-driving baseline (Algorithm lines 2, 3, 12 only) and forgets the candidate's history.
/// Used by an ECU supervisor when the object list is degraded.
void controller_suspend_cutin(Controller& c, bool suspended);

/// A step without the configured controller (an ECU fallback command a_fallback): the motion
/// estimates are updated, the safety envelope still applies to the objects in `in` (it may only
/// strengthen the braking), and the command enters the delay histories a(0..q-1|t).
/// `ego_known` false: no ego state, so no envelope (the command is a_fallback).
void controller_fallback_step(Controller& c, const ControllerInput& in, bool ego_known, double a_fallback,
                              ControllerOutput& out);

/// Index of the preceding vehicle of `self` among `objects` (eqn determine_preceding_vehicle),
/// ignoring objects[exclude]; -1 if none.
int find_predecessor(const Geometry& g, const VehicleState& self, const TrackedObject* objects, int n,
                     int exclude = -1);

}  // namespace ecodrive
