// The ECU core driven by a CAN port that plays a recorded bus back (see ecu_replay.hpp).
#include "ecodrive_ecu/ecu_replay.hpp"

#include "ecodrive_hal/messages.hpp"

namespace ecodrive::ecu {

namespace {

void probe_begin(const ReplayProbe& p, ReplayPhase ph) {
  if (p.begin != nullptr) { p.begin(p.self, ph); }
}
void probe_end(const ReplayProbe& p, ReplayPhase ph) {
  if (p.end != nullptr) { p.end(p.self, ph); }
}

// One control step at now_us (step time t_s), then its frames out through the port.
bool control_step(EcuCore& e, const hal::CanPort& port, const ReplayProbe& probe, double t_s, std::uint64_t now_us,
                  ReplayStats& stats) {
  probe_begin(probe, ReplayPhase::kStep);
  ecu_step(e, t_s, now_us);
  probe_end(probe, ReplayPhase::kStep);
  EcuTxFrames tx{};
  probe_begin(probe, ReplayPhase::kTransmit);
  ecu_transmit(e, 0U, false, tx);
  probe_end(probe, ReplayPhase::kTransmit);
  bool ok = true;
  for (int i = 0; i < tx.count; ++i) {
    hal::CanFrame& f = tx.frames[i];
    f.timestamp_us = now_us;
    if (hal::port_send(port, f) == hal::PortStatus::kOk) {
      ++stats.frames_sent;
    } else {
      ok = false;
    }
  }
  if (probe.step_done != nullptr) { probe.step_done(probe.self, stats.steps); }
  ++stats.steps;
  return ok;
}

}  // namespace

bool ecu_rx_filter_passes(const hal::CanFrame& f) {
  const unsigned format_bits = static_cast<unsigned>(hal::kCanFlagFd) | static_cast<unsigned>(hal::kCanFlagBrs);
  if ((f.flags & ~format_bits) != 0U) { return false; }  // extended, RTR and error frames: not ours
  // The DBC's receive set of the ECU node, as the Linux runtime's kernel filters (socketcan_filters_for).
  const int i = hal::message_index(f.id);
  return i >= 0 && (hal::kMessages[static_cast<std::size_t>(i)].receivers & hal::node_bit(hal::NodeId::kEcu)) != 0U;
}

const char* replay_end_name(ReplayEnd r) {
  switch (r) {
    case ReplayEnd::kEndOfLog: return "end_of_log";
    case ReplayEnd::kStop: return "stop";
    case ReplayEnd::kReceiveError: return "receive_error";
    case ReplayEnd::kSendError: return "send_error";
    case ReplayEnd::kTimeBackwards: return "time_backwards";
    case ReplayEnd::kTooManySteps: return "too_many_steps";
    case ReplayEnd::kInitFailed: return "init_failed";
  }
  return "?";
}

ReplayEnd ecu_replay(EcuCore& e, const EcuConfig& config, const hal::CanPort& port, const ReplayProbe& probe,
                     ReplayStats& stats) {
  stats = ReplayStats{};
  const bool lockstep = config.clock == EcuClock::kLockstep;
  bool started = false;
  std::uint64_t last_us = 0U;
  std::uint64_t next_step_us = 0U;  // real time: time of the next control step
  // Each pass takes one frame; the port's end of log ends the loop. The bound covers every log the
  // step limit admits (at most 2^32 frames are counted).
  for (std::uint64_t pass = 0U; pass <= 0xFFFFFFFFULL; ++pass) {
    hal::CanFrame f{};
    const hal::PortStatus st = hal::port_receive(port, f);
    if (st == hal::PortStatus::kEndOfLog) { return ReplayEnd::kEndOfLog; }
    if (st != hal::PortStatus::kOk) { return ReplayEnd::kReceiveError; }
    ++stats.frames_read;
    if (!started) {
      // The core starts at the log's first timestamp (lockstep logs of the SIL start at 0).
      if (!ecu_init(e, config, f.timestamp_us)) { return ReplayEnd::kInitFailed; }
      started = true;
      next_step_us = f.timestamp_us;
    } else if (f.timestamp_us < last_us) {
      return ReplayEnd::kTimeBackwards;
    } else {
      // in order
    }
    last_us = f.timestamp_us;
    // Real time: every step whose time lies before this frame runs first.
    while (!lockstep && f.timestamp_us > next_step_us) {
      if (stats.steps >= kReplayMaxSteps) { return ReplayEnd::kTooManySteps; }
      const double t_s = 0.1 * static_cast<double>(stats.steps);
      if (!control_step(e, port, probe, t_s, next_step_us, stats)) { return ReplayEnd::kSendError; }
      next_step_us += kEcuStepPeriodUs;
    }
    if (!ecu_rx_filter_passes(f)) { continue; }
    ++stats.frames_ecu;
    probe_begin(probe, ReplayPhase::kReceive);
    const EcuEvent ev = ecu_on_frame(e, f);
    probe_end(probe, ReplayPhase::kReceive);
    if (!lockstep) { continue; }
    if (ev == EcuEvent::kStep) {
      if (stats.steps >= kReplayMaxSteps) { return ReplayEnd::kTooManySteps; }
      const double t_s = 0.1 * static_cast<double>(e.sync_step);
      if (!control_step(e, port, probe, t_s, f.timestamp_us, stats)) { return ReplayEnd::kSendError; }
    } else if (ev == EcuEvent::kReset) {
      static_cast<void>(ecu_init(e, config, f.timestamp_us));
      ++stats.resets;
    } else if (ev == EcuEvent::kStop) {
      return ReplayEnd::kStop;
    } else {
      // data frame: nothing to do now
    }
  }
  return ReplayEnd::kEndOfLog;
}

}  // namespace ecodrive::ecu
