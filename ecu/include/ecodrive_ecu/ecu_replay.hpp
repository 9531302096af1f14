#pragma once
// The ECU core driven by a CAN port that plays a recorded bus back (a candump log of a SIL run):
// one driver loop, the same source on the host (tools/target/ecu_can_replay) and on the Cortex-M7
// image (target/src/can_main.cpp), so the two transmit the same frames bit for bit. Heap-free.
//
// Every frame the port delivers passes the ECU's acceptance filter (the mailbox filter of an MCU,
// the SocketCAN filter of the Linux runtime) and goes to ecu_on_frame. The 10 Hz step follows the
// log's time base: lockstep logs (EcuClock::kLockstep) step on every SilSync Step frame at that
// frame's timestamp, as the SIL's ECU did; real-time logs step at every 100 ms of the log's
// timestamps, starting at the first frame's, after all frames stamped up to that time. After each
// step the ControllerOutput, Heartbeat and EcuDiag frames go out through the same port, stamped
// with the step time; the Heartbeat's StepTime is 0 (a replay has no wall clock to report; the
// image reports instructions beside it).

#include <cstdint>

#include "ecodrive_ecu/ecu_core.hpp"
#include "ecodrive_hal/can_port.hpp"

namespace ecodrive::ecu {

/// Control period of the ECU step [us] (10 Hz).
inline constexpr std::uint64_t kEcuStepPeriodUs = 100000U;
/// Most control steps one replay runs (one hour at 10 Hz): a bound on the loop, also against a
/// time jump in a real-time log.
inline constexpr std::uint32_t kReplayMaxSteps = 36000U;

/// True if the ECU's acceptance filter passes the frame: a standard-id data frame of a message the
/// DBC names the ECU as receiver of (what the Linux runtime's SocketCAN filters and an MCU's mailbox
/// filters accept).
bool ecu_rx_filter_passes(const hal::CanFrame& f);

/// Parts of one replayed control period that a probe may measure.
enum class ReplayPhase : std::uint8_t {
  kReceive = 0,   ///< ecu_on_frame of one frame (receiver: E2E, SecOC verification, decode, tracks)
  kStep = 1,      ///< ecu_step (supervision + controller_step or the fallback step)
  kTransmit = 2,  ///< ecu_transmit (encode, E2E protection, SecOC signing of the three frames)
  kCount = 3,     ///< number of phases (not a phase)
};

/// Observer of the loop (the image's instruction counter); null members are not called.
struct ReplayProbe {
  void* self = nullptr;                                         ///< observer state
  void (*begin)(void* self, ReplayPhase p) = nullptr;           ///< a phase starts
  void (*end)(void* self, ReplayPhase p) = nullptr;             ///< a phase ends
  void (*step_done)(void* self, std::uint32_t step) = nullptr;  ///< step's frames were sent
};

/// Why a replay ended.
enum class ReplayEnd : std::uint8_t {
  kEndOfLog = 0,       ///< the port reported kEndOfLog (normal end)
  kStop = 1,           ///< lockstep: SilSync Stop
  kReceiveError = 2,   ///< the port failed to deliver a frame (bad log line, I/O error)
  kSendError = 3,      ///< the port refused a transmitted frame
  kTimeBackwards = 4,  ///< a frame stamped earlier than the one before it
  kTooManySteps = 5,   ///< more than kReplayMaxSteps control steps
  kInitFailed = 6,     ///< ecu_init rejected the configuration (nothing replayed)
};

/// Name of a ReplayEnd for logs.
const char* replay_end_name(ReplayEnd r);

/// Counters of one replay.
struct ReplayStats {
  std::uint32_t frames_read = 0;  ///< frames the port delivered
  std::uint32_t frames_ecu = 0;   ///< frames that passed the acceptance filter
  std::uint32_t steps = 0;        ///< control steps run
  std::uint32_t frames_sent = 0;  ///< frames transmitted
  std::uint32_t resets = 0;       ///< lockstep: SilSync Reset (core re-initialised)
};

/// Replay the port's frames through a core initialised with `config` at the first frame's time
/// (config.clock selects the step schedule, see above); frames go out through the same port.
ReplayEnd ecu_replay(EcuCore& e, const EcuConfig& config, const hal::CanPort& port, const ReplayProbe& probe,
                     ReplayStats& stats);

}  // namespace ecodrive::ecu
