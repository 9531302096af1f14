#pragma once
// Measurement hooks of the control step: ECODRIVE_PROFILE_BEGIN(part) / ECODRIVE_PROFILE_END(part)
// bracket one part of controller_step (game, estimator, each QP solve, ...). On the host they
// compile to nothing; on the ECU target (ECODRIVE_PROFILE_TARGET, set by target/CMakeLists.txt)
// they read the CMSDK timer and accumulate instructions per part (target/src/profile_target.cpp,
// reported by the image per step; docs/target.md). Parts may nest (the step contains the others)
// and a part may be entered several times per step: its counts add up.

#include <cstdint>

namespace ecodrive {

/// Parts of one control step whose instruction counts are reported (docs/target.md).
enum class ProfilePart : std::uint8_t {
  kStep = 0,       ///< the whole controller_step
  kEstimator = 1,  ///< role estimator update (eqn role_prop_update)
  kGame = 2,       ///< one slice of the leader-follower game (eqn follower_decision_strategy; game_run_slice)
  kMpcBuild = 3,   ///< MPC data: linear term and bounds of the condensed QP (eqn mpc_discrete)
  kQpSolve0 = 4,   ///< first QP solve of the step
  kQpSolve1 = 5,   ///< second QP solve of the step (e.g. the other role)
  kEnvelope = 6,   ///< the safety envelope's final check (safety_envelope.hpp)
  kOther = 7,      ///< anything else worth bracketing (plant, codec, ...)
  kCount = 8,      ///< number of parts (not a part)
};

/// Start of a bracketed part (target only; see ECODRIVE_PROFILE_BEGIN).
void profile_begin(ProfilePart part) noexcept;
/// End of a bracketed part (target only; see ECODRIVE_PROFILE_END).
void profile_end(ProfilePart part) noexcept;

}  // namespace ecodrive

#if defined(ECODRIVE_PROFILE_TARGET)
/// Open the bracket of `part` (an ecodrive::ProfilePart enumerator name, e.g. kGame).
#define ECODRIVE_PROFILE_BEGIN(part) ::ecodrive::profile_begin(::ecodrive::ProfilePart::part)
/// Close the bracket of `part`.
#define ECODRIVE_PROFILE_END(part) ::ecodrive::profile_end(::ecodrive::ProfilePart::part)
#else
#define ECODRIVE_PROFILE_BEGIN(part) static_cast<void>(0)
#define ECODRIVE_PROFILE_END(part) static_cast<void>(0)
#endif
