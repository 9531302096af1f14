#pragma once
// One control step as the ECU image and the host replay run it: the mapping between trace
// records (trace_format.hpp) and ecodrive::controller_step (controller.hpp). Compiled from the
// same source on the host (tools/target/ecu_replay) and on the target (ecodrive_ecu), so the two
// runs differ only by compiler and libm. The record layouts below are what the SIL writes.

#include <cstdint>

#include "ecodrive/controller.hpp"

namespace ecodrive::target {

/// Doubles per tracked object in an input record: s, v, l, id, valid (1.0 / 0.0).
inline constexpr std::uint32_t kObjectFields = 5U;
/// Doubles per input record: t, ego s, ego v, ego l, n_objects, then kMaxObjects objects.
inline constexpr std::uint32_t kInputFields = 5U + (kObjectFields * static_cast<std::uint32_t>(kMaxObjects));

/// Fields of one output record (doubles; enums, flags and ids as exact small integers).
enum class OutputField : std::uint32_t {
  kAccelCommand = 0,       ///< a_d(t) [m/s^2]
  kPowertrainCommand = 1,  ///< u_s(t) = rho(v) + a_d(t) [m/s^2] (eqn ucomp_ftil)
  kMode = 2,               ///< ControlMode
  kPLeader = 3,            ///< P(cut-in vehicle is the leader) (eqn role_prop_update)
  kCutinPredicted = 4,     ///< Sigma not empty (eqn subset_roles)
  kSigmaMask = 5,          ///< bit 0 leader, bit 1 follower in Sigma
  kPredecessorId = 6,      ///< id of the predecessor, -1 if none
  kCutinId = 7,            ///< id of the potential cut-in vehicle, -1 if none
  kQp0Status = 8,          ///< qp_nocutin: qp::Status, iterations, active rows, objective
  kQp0Iterations = 9,
  kQp0Active = 10,
  kQp0Objective = 11,
  kQp1Status = 12,         ///< qp_cutin: same four fields
  kQp1Iterations = 13,
  kQp1Active = 14,
  kQp1Objective = 15,
  kFallback = 16,          ///< MpcFallback
  kCount = 17,
};
/// Doubles per output record.
inline constexpr std::uint32_t kOutputFields = static_cast<std::uint32_t>(OutputField::kCount);

/// Why a configuration word of a trace header was rejected.
enum class ConfigError : std::uint8_t { kNone = 0, kBadKind = 1, kBadDelay = 2, kBadPreset = 3, kInitFailed = 4 };

/// Configuration word of a trace header for `config` recorded with preset 0 (paper_fit) or 1.
std::uint32_t encode_config(ControllerKind kind, int mpc_delay_steps, std::uint32_t preset) noexcept;

/// Decode a header configuration word and initialise the step's static controller with it.
ConfigError ecu_init(std::uint32_t config_word) noexcept;

/// Fill a ControllerInput from an input record (the SIL side writes with encode_input).
void decode_input(const double (&rec)[kInputFields], ControllerInput& in) noexcept;
/// Write a ControllerInput as an input record.
void encode_input(const ControllerInput& in, double (&rec)[kInputFields]) noexcept;
/// Write a ControllerOutput as an output record.
void encode_output(const ControllerOutput& out, double (&rec)[kOutputFields]) noexcept;

/// Run controller_step on one input record and fill the output record.
void ecu_step(const double (&in)[kInputFields], double (&out)[kOutputFields]) noexcept;

}  // namespace ecodrive::target
