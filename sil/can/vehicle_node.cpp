// The SIL vehicle node: plant, cut-in agent, traffic; sensor frames out, commands in.
#include "ecodrive_sil_can/vehicle_node.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ecodrive::silcan {

namespace {

// ControlMode numbering of the CSV (sil::write_csv) from the DBC CtrlMode.
int csv_mode(hal::CtrlMode m) {
  switch (m) {
    case hal::CtrlMode::kOvm: return static_cast<int>(ControlMode::kOvm);
    case hal::CtrlMode::kEcoMpc: return static_cast<int>(ControlMode::kEcoNoCutin);
    case hal::CtrlMode::kCutInAware: return static_cast<int>(ControlMode::kEcoCutin);
    case hal::CtrlMode::kInactive:
    case hal::CtrlMode::kFallback: return static_cast<int>(ControlMode::kFallback);
    case hal::CtrlMode::kSafetyOverride: return static_cast<int>(ControlMode::kSafetyOverride);
  }
  return static_cast<int>(ControlMode::kFallback);
}

}  // namespace

bool is_safety_override(hal::CtrlMode m) { return m == hal::CtrlMode::kSafetyOverride; }

bool node_init(VehicleNode& n, const sil::Scenario& sc, ControllerKind kind, bool lockstep, const hal::MacEngine* mac,
               std::string& error) {
  if (mac == nullptr) {
    error = "node_init: no SecOC key (MAC engine): EgoState cannot be authenticated";
    return false;
  }
  if (sc.traffic.size() + (sc.with_cutin ? 1U : 0U) > hal::kNumObjectSlots) {
    error = "node_init: more surrounding vehicles than object slots (8)";
    return false;
  }
  if (std::fabs(sc.dt_s - 0.1) > 1e-12) {
    error = "node_init: the CAN path runs the 10 Hz ECU: dt must be 0.1 s";
    return false;
  }
  if (!sil::world_init(n.world, sc, error)) {
    error = "node_init: " + error;
    return false;
  }
  n.kind = kind;
  n.lockstep = lockstep;
  // The SIL plays the vehicle, the sensor fusion and the lockstep master (DBC senders).
  n.tx = hal::tx_for(kSilNodes, mac);
  hal::ReceiverConfig rc{};
  rc.expected_mask = hal::kVehicleExpectedMask;
  rc.mac = mac;
  hal::receiver_init(n.rx, rc, 0U);
  n.last_output_updates = 0U;
  n.held_accel = 0.0;
  n.hold_left = 0;
  n.step_start_us = 0U;
  n.nan_ego_speed = false;
  n.result = sil::RunResult{};
  n.result.samples.reserve(static_cast<std::size_t>(sc.steps));
  n.stats = VehicleStats{};
  return true;
}

void node_sensor_frames(VehicleNode& n, std::uint64_t t_us, unsigned which, std::vector<hal::CanFrame>& out) {
  // State at t_us inside the current step (sil::world_sample: exact kinematics for the ego and the
  // traffic, linear interpolation for the agent; the stepped states at the end of the step).
  double tau = (t_us > n.step_start_us) ? static_cast<double>(t_us - n.step_start_us) * 1e-6 : 0.0;
  tau = std::min(tau, n.world.sc.dt_s);
  VehicleState ego{};
  TrackedObject others[kMaxObjects]{};
  const int count = sil::world_sample(n.world, tau, ego, others);
  hal::CanFrame f{};
  if ((which & 1U) != 0U) {
    hal::EgoState e{};
    e.ego_speed_mps = n.nan_ego_speed ? std::numeric_limits<double>::quiet_NaN() : ego.v;
    e.ego_accel_mps2 = n.world.ego_accel;
    if (hal::tx_encode(n.tx, e, f).ok()) {
      f.timestamp_us = t_us;
      out.push_back(f);
      ++n.stats.frames_sent;
    } else {
      ++n.stats.encode_failures;
    }
  }
  if ((which & 2U) == 0U) { return; }
  const hal::SignalSpec& dist = hal::message_spec(hal::MessageIndex::kObject_0)
                                    .signals[static_cast<int>(hal::ObjectSignal::kObjDistLong)];
  for (std::size_t slot = 0; slot < hal::kNumObjectSlots; ++slot) {
    hal::Object o{};
    if (static_cast<int>(slot) < count && others[slot].valid) {
      const VehicleState& x = others[slot].x;
      const double d = x.s - ego.s;
      if (d >= dist.minimum && d <= dist.maximum) {
        o.obj_quality = 7U;
        o.obj_id = others[slot].id;
        o.obj_dist_long_m = d;
        o.obj_rel_speed_mps = x.v - ego.v;
        o.obj_lat_offset_m = x.l - ego.l;
        o.obj_meas_age_s = 0.0;
      } else {
        ++n.stats.out_of_sensor_range;  // beyond the sensor's range: reported as an empty slot
      }
    }
    if (hal::tx_encode_object(n.tx, o, slot, f).ok()) {
      f.timestamp_us = t_us;
      out.push_back(f);
      ++n.stats.frames_sent;
    } else {
      ++n.stats.encode_failures;
    }
  }
}

hal::CanFrame node_sync_frame(VehicleNode& n, hal::SyncCmd cmd, std::uint32_t step, std::uint64_t t_us) {
  hal::SilSync s{};
  s.sync_cmd = cmd;
  s.step_counter = step;
  hal::CanFrame f{};
  static_cast<void>(hal::tx_encode(n.tx, s, f));  // always in range
  f.timestamp_us = t_us;
  ++n.stats.frames_sent;
  return f;
}

void node_on_frame(VehicleNode& n, const hal::CanFrame& f) {
  const hal::RxVerdict v = hal::receiver_on_frame(n.rx, f);
  if (hal::rx_accepted(v) && f.id == hal::kHeartbeatId) {
    const hal::Heartbeat& h = n.rx.inputs.heartbeat.value;
    ++n.stats.heartbeats;
    n.stats.last_overruns = h.loop_overruns;
    n.stats.last_rejected = h.rejected_frames;
    n.stats.max_step_time_us = std::max<std::uint32_t>(n.stats.max_step_time_us, static_cast<std::uint32_t>(h.step_time_us));
  }
  if (hal::rx_accepted(v) && f.id == hal::kEcuDiagId) {
    n.stats.ecu_second_source = n.rx.inputs.ecu_diag.value.second_source;
    n.stats.ecu_mac_failures = n.rx.inputs.ecu_diag.value.mac_failures;
  }
}

void node_step(VehicleNode& n, std::uint64_t now_us) {
  sil::World& w = n.world;
  const sil::Scenario& sc = w.sc;
  hal::receiver_update(n.rx, now_us);
  const hal::Latest<hal::ControllerOutput>& cmd = n.rx.inputs.controller;
  // Only a command whose E2E state machine is VALID counts (hal receiver_usable): a second sender,
  // a replay or forged frames make it INVALID.
  const bool usable = hal::receiver_usable(n.rx, hal::MessageIndex::kControllerOutput);
  const bool fresh = usable && (n.lockstep ? (cmd.updates > n.last_output_updates) : cmd.valid);
  n.last_output_updates = cmd.updates;
  n.stats.second_source = n.rx.rejects.second_source;
  n.stats.invalid_events = n.rx.rejects.sm_invalid;
  n.stats.mac_failures = n.rx.rejects.bad_mac;
  n.stats.stale_freshness = n.rx.rejects.stale_freshness;
  // Without a fresh usable command the vehicle holds the last valid one for kCommandHoldSteps
  // steps, then brakes gently on its own (ACC drop-out behaviour).
  double a_d = sc.params.mpc.fallback_accel;
  if (fresh) {
    a_d = cmd.value.desired_accel_mps2;
    n.held_accel = a_d;
    n.hold_left = kCommandHoldSteps;
    ++n.stats.commands_applied;
    if (cmd.value.ctrl_mode == hal::CtrlMode::kFallback) { ++n.stats.ecu_fallback_steps; }
    if (is_safety_override(cmd.value.ctrl_mode)) { ++n.stats.safety_override_steps; }
  } else {
    ++n.stats.commands_missing;
    ++n.stats.own_fallback_steps;
    if (n.stats.first_own_fallback_step < 0) { n.stats.first_own_fallback_step = w.k; }
    if (n.hold_left > 0) {
      --n.hold_left;
      a_d = n.held_accel;
      ++n.stats.commands_held;
    } else {
      // Never weaker than the last valid command: if it braked harder than the gentle fallback
      // (e.g. a safety-envelope override), keep that braking.
      a_d = std::min(a_d, n.held_accel);
    }
  }
  if (n.rx.inputs.heartbeat.updates > 0U) {
    const auto r = static_cast<std::size_t>(n.rx.inputs.heartbeat.value.fallback_reason);
    if (r < 6U) { ++n.stats.reason_steps[r]; }
  }
  sil::StepCommand c;
  c.accel_command = a_d;
  c.powertrain_command = compensated_command(sc.params.powertrain.resistance, w.plant.x.v, a_d);
  c.predecessor_id = (fresh && cmd.value.predecessor_id != hal::kPredecessorIdNone)
                         ? static_cast<int>(cmd.value.predecessor_id)
                         : -1;
  if (!fresh) {
    TrackedObject objs[kMaxObjects]{};
    const int n_objs = sil::world_objects(w, objs);
    const int i = find_predecessor(sc.params.geometry, w.plant.x, objs, n_objs);
    c.predecessor_id = (i >= 0) ? static_cast<int>(objs[i].id) : -1;
  }
  c.cutin_flag = fresh && cmd.value.cut_in_flag;
  c.p_leader = fresh ? cmd.value.p_leader : 0.5;
  c.mode = fresh ? csv_mode(cmd.value.ctrl_mode) : static_cast<int>(ControlMode::kFallback);
  c.sigma_mask = c.cutin_flag ? 1 : 0;  // CAN carries CutInFlag only, not which roles are in Sigma
  const hal::Heartbeat& hb = n.rx.inputs.heartbeat.value;
  c.qp_iterations = hb.qp_iterations;
  c.qp_status = static_cast<int>(hb.qp_status);
  c.qp2_iterations = 0;  // not on the bus
  c.max_qp_iterations = hb.qp_iterations;
  c.qp_failure = n.kind != ControllerKind::kOvm && c.mode == static_cast<int>(ControlMode::kFallback);
  c.tracks_belief = n.kind == ControllerKind::kCutinAware;
  // The sample, then agent, plant and traffic advance from the same time-t world (sil/world.hpp).
  sil::StepRecord r = sil::world_record_begin(w, c, n.result);
  sil::world_advance(w, c.powertrain_command);
  sil::world_record_end(w, r, n.result);
  n.step_start_us = now_us;
}

void node_finish(VehicleNode& n) { n.result.energy = n.world.plant.energy_j_per_kg; }

}  // namespace ecodrive::silcan
