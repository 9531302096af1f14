#pragma once
// The SIL's side of the CAN bus: the virtual vehicle (EgoPlant: delay, saturation, resistance),
// the cut-in agent and the traffic of a Scenario, publishing what a vehicle and a sensor-fusion
// node would (EgoState, Object_0..7) and applying the ECU's ControllerOutput. The ECU sends the
// desired acceleration a_d; the vehicle applies u_s = rho(v) + a_d with its own speed (eqn ucomp_ftil).

#include <cstdint>
#include <string>
#include <vector>

#include "ecodrive_hal/receiver.hpp"
#include "ecodrive_hal/tx.hpp"
#include "ecodrive_sil/world.hpp"

namespace ecodrive::silcan {

/// Counters of the vehicle node (what it sent, what it received, what it applied).
struct VehicleStats {
  std::uint32_t frames_sent = 0;          ///< sensor + sync frames produced
  std::uint32_t encode_failures = 0;      ///< sensor values the codec refused (NaN, out of DBC range): not sent
  std::uint32_t out_of_sensor_range = 0;  ///< object samples outside the ObjDistLong range: slot sent empty
  std::uint32_t commands_applied = 0;     ///< steps driven by a fresh ECU command
  std::uint32_t commands_missing = 0;     ///< steps without one: vehicle-side fallback a_d applied
  std::uint32_t heartbeats = 0;           ///< heartbeats accepted
  std::uint32_t ecu_fallback_steps = 0;   ///< steps whose command had CtrlMode Fallback
  std::uint32_t safety_override_steps = 0;  ///< steps whose command came from the ECU's safety envelope
  std::uint32_t reason_steps[6] = {};     ///< steps per FallbackReason of the latest heartbeat
  std::uint8_t last_overruns = 0;         ///< LoopOverruns of the latest heartbeat
  std::uint16_t last_rejected = 0;        ///< RejectedFrames of the latest heartbeat
  std::uint32_t max_step_time_us = 0;     ///< largest StepTime reported
  std::uint32_t commands_held = 0;        ///< steps that held the last valid command (no usable new one)
  std::uint32_t own_fallback_steps = 0;   ///< steps that held or braked on the vehicle's own
  int first_own_fallback_step = -1;       ///< first such step (-1: none)
  std::uint32_t second_source = 0;        ///< DTC: ControllerOutput/Heartbeat INVALID with a second sender's signature
  std::uint32_t invalid_events = 0;       ///< ControllerOutput/Heartbeat entries into INVALID
  std::uint8_t ecu_second_source = 0;     ///< SecondSource of the latest EcuDiag (the ECU's DTC)
  std::uint32_t mac_failures = 0;         ///< ControllerOutput frames whose SecOC MAC did not verify
  std::uint32_t stale_freshness = 0;      ///< authentic ControllerOutput frames with old freshness (replays)
  std::uint8_t ecu_mac_failures = 0;      ///< MacFailures of the latest EcuDiag (EgoState, ECU side)
};

/// True when the ECU's CtrlMode says its safety envelope overrode the controller this step.
bool is_safety_override(hal::CtrlMode m);
/// Steps the vehicle holds the last valid command when no usable new one came (lockstep; in real
/// time the ControllerOutput timeout of 3 cycles is the hold), before it brakes gently on its own.
constexpr int kCommandHoldSteps = 1;

/// DBC nodes the SIL plays: the vehicle, the sensor fusion and the lockstep master (its transmit
/// whitelist and its receive filters).
constexpr std::uint8_t kSilNodes = static_cast<std::uint8_t>(
    hal::node_bit(hal::NodeId::kVehicle) | hal::node_bit(hal::NodeId::kFusion) | hal::node_bit(hal::NodeId::kSil));

/// The virtual vehicle and its surroundings.
struct VehicleNode {
  sil::World world{};                   ///< plant, cut-in agent, scripted traffic (sil/world.hpp)
  ControllerKind kind = ControllerKind::kEcoBaseline;  ///< what the ECU runs (for time_to_belief)
  bool lockstep = true;                 ///< lockstep: a command counts if it arrived this step
  hal::Transmitter tx{};
  hal::Receiver rx{};
  std::uint32_t last_output_updates = 0;
  std::uint64_t step_start_us = 0;      ///< time the current step started (real-time sensor sampling)
  double held_accel = 0.0;              ///< last command applied from a usable frame
  int hold_left = 0;                    ///< steps it may still be held
  bool nan_ego_speed = false;           ///< fault injection: publish NaN as the ego speed
  sil::RunResult result;
  VehicleStats stats{};
};

/// Set the node up for a scenario; `mac` is its SecOC MAC seam (signs EgoState, verifies
/// ControllerOutput; not owned, must outlive the node). False with `error` on a bad scenario or
/// without a MAC engine.
bool node_init(VehicleNode& n, const sil::Scenario& sc, ControllerKind kind, bool lockstep, const hal::MacEngine* mac,
               std::string& error);
/// True when the scenario's steps are all done.
inline bool node_done(const VehicleNode& n) { return n.world.k >= n.world.sc.steps; }
/// The sensor frames at time t_us: EgoState then Object_0..7 (slot i = i-th surrounding vehicle,
/// the cut-in vehicle first). Which messages: bit 0 EgoState, bit 1 the objects.
void node_sensor_frames(VehicleNode& n, std::uint64_t t_us, unsigned which, std::vector<hal::CanFrame>& out);
/// The SilSync frame of step `step`.
hal::CanFrame node_sync_frame(VehicleNode& n, hal::SyncCmd cmd, std::uint32_t step, std::uint64_t t_us);
/// Validate one frame from the ECU (ControllerOutput, Heartbeat).
void node_on_frame(VehicleNode& n, const hal::CanFrame& f);
/// Apply the ECU's command (or the vehicle fallback), record the sample, advance the world by dt.
void node_step(VehicleNode& n, std::uint64_t now_us);
/// Finish the run: result.energy etc.
void node_finish(VehicleNode& n);

}  // namespace ecodrive::silcan
