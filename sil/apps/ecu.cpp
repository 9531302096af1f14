// The ECU runtime for Linux: the ECU core behind a SocketCAN port.
//
//   ecu --can IFNAME [--lockstep] [--scenario FILE] [--controller ovm|eco|cutin]
//       [--duration S] [--rt-priority P] [--idle-timeout S] [--stats FILE]
//
// Real time (default): 10 ms ticks on CLOCK_MONOTONIC absolute deadlines (clock_nanosleep
// TIMER_ABSTIME); every tick drains the socket, every 10th runs the control step; the execution
// time of every step is measured, overruns counted and sent in the Heartbeat. SCHED_FIFO and
// mlockall are tried (reported when not permitted). Lockstep: one control step per SilSync frame,
// frames stamped with the step time; ends on SilSync Stop or after --idle-timeout without frames.
// The controller configuration comes from the scenario file (as the SIL's), --controller overrides.
#include <poll.h>

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <string>

#include "ecodrive_ecu/ecu_core.hpp"
#include "ecodrive_ecu/ecu_linux.hpp"
#include "ecodrive_hal_linux/key_file.hpp"
#include "ecodrive_hal_linux/socketcan.hpp"
#include "ecodrive_sil_can/can_loop.hpp"
#include "ecodrive_tools/cli.hpp"
#include "ecodrive_tools/parse_number.hpp"

namespace {

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

constexpr const char* kUsage =
    "usage: ecu --can IFNAME --key FILE [--lockstep] [--scenario FILE] [--controller ovm|eco|cutin]\n"
    "           [--duration S] [--rt-priority P] [--idle-timeout S] [--stats FILE]\n"
    "       ecu --help\n"
    "\n"
    "options:\n"
    "  --can IFNAME       SocketCAN interface (1 to 15 characters), required\n"
    "  --key FILE         SecOC AES-128 key file (32 hex digits; sil/keys/secoc_test.key is a test\n"
    "                     key), required: verifies EgoState, signs ControllerOutput\n"
    "  --lockstep         one control step per SilSync frame (default: real time, 10 ms ticks)\n"
    "  --scenario FILE    controller configuration from this scenario file\n"
    "  --controller C     ovm, eco or cutin (overrides the scenario's)\n"
    "  --duration S       real time: stop after S seconds, in [0, 1e6]; 0 (default) runs until a signal\n"
    "  --rt-priority P    SCHED_FIFO priority, an integer in [1, 99] (default 50)\n"
    "  --idle-timeout S   lockstep: stop after S seconds without frames, in (0, 1e6] (default 10)\n"
    "  --stats FILE       write the cycle statistics to FILE (checked writable before the run)\n"
    "  --help             print this text and exit 0\n"
    "\n"
    "exit status: 0 done, 1 run or I/O error (CAN port, writing --stats), 2 usage or input error\n";

int usage_error(const std::string& msg) {
  std::fprintf(stderr, "ecu: %s\nrun 'ecu --help' for the options\n", msg.c_str());
  return 2;
}

ecodrive::hal::PortStatus send_retry(ecodrive::hal::SocketCan& can, const ecodrive::hal::CanFrame& f) {
  ecodrive::hal::PortStatus st = can.send(f);
  for (int i = 0; i < 100 && st == ecodrive::hal::PortStatus::kWouldBlock; ++i) {
    ecodrive::ecu::sleep_until_ns(ecodrive::ecu::monotonic_ns() + 200000U);
    st = can.send(f);
  }
  return st;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace ecodrive;
  std::string ifname, scenario_path, controller, stats_path, key_path;
  bool lockstep = false;
  double duration_s = 0.0, idle_timeout_s = 10.0;
  int prio = 50;
  namespace tools = ecodrive::tools;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    std::string v;
    std::string err;
    auto value = [&]() { return tools::option_value(argc, argv, i, v, err); };
    auto number = [&](double& out, double lo, double hi, bool open_lo, const char* range) {
      if (!value()) { return false; }
      auto e = tools::parse_double(v, out, lo, hi);
      if (e == tools::ParseError::kOk && open_lo && out <= lo) { e = tools::ParseError::kOutOfRange; }
      if (e != tools::ParseError::kOk) {
        err = tools::describe_parse_error(a, e, v) + " (" + range + ")";
        return false;
      }
      return true;
    };
    if (a == "--key") {  // the SecOC key file, read after the options
      if (!value()) { return usage_error(err); }
      key_path = v;
      continue;
    }
    bool ok = true;
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (a == "--can") {
      ok = value();
      if (ok && (v.empty() || v.size() >= 16)) {
        err = "--can: interface name must have 1 to 15 characters, not '" + v + "'";
        ok = false;
      }
      ifname = v;
    } else if (a == "--lockstep") { lockstep = true; }
    else if (a == "--scenario") { ok = value(); scenario_path = v; }
    else if (a == "--controller") { ok = value(); controller = v; }
    else if (a == "--duration") { ok = number(duration_s, 0.0, 1e6, false, "seconds in [0, 1e6]"); }
    else if (a == "--idle-timeout") { ok = number(idle_timeout_s, 0.0, 1e6, true, "seconds in (0, 1e6]"); }
    else if (a == "--rt-priority") {
      ok = value();
      if (ok) {
        const auto e = tools::parse_int<int>(v, prio, 1, 99);
        if (e != tools::ParseError::kOk) {
          err = tools::describe_parse_error(a, e, v) + " (an integer in [1, 99])";
          ok = false;
        }
      }
    } else if (a == "--stats") { ok = value(); stats_path = v; }
    else if (!a.empty() && a[0] == '-') {
      err = "unknown option '" + a + "'";
      ok = false;
    } else {
      err = "unexpected argument '" + a + "'";
      ok = false;
    }
    if (!ok) { return usage_error(err); }
  }
  if (ifname.empty()) { return usage_error("no --can IFNAME given"); }
  if (key_path.empty()) { return usage_error("no --key FILE given (SecOC key; sil/keys/secoc_test.key for tests)"); }
  hal::ScopedMac mac;
  std::string key_error;
  if (!hal::load_key_mac(key_path.c_str(), mac.mac, key_error)) {
    std::fprintf(stderr, "ecu: %s\n", key_error.c_str());
    return 2;
  }
  const hal::MacEngine engine = hal::mbedtls_mac_engine(mac.mac);
  silcan::ScenarioFile sf;
  std::string error;
  if (!scenario_path.empty() && !silcan::load_scenario_file(scenario_path, sf, error)) {
    std::fprintf(stderr, "ecu: %s\n", error.c_str());
    return 2;
  }
  if (!controller.empty() && !silcan::parse_controller_kind(controller, sf.ctrl.kind)) {
    std::fprintf(stderr, "ecu: unknown controller '%s' (ovm, eco, cutin)\n", controller.c_str());
    return 2;
  }
  // --stats is opened before the run so an unwritable path fails at once, not after it.
  std::FILE* stats_file = nullptr;
  if (!stats_path.empty()) {
    stats_file = std::fopen(stats_path.c_str(), "w");
    if (stats_file == nullptr) {
      std::fprintf(stderr, "ecu: --stats: cannot write '%s' (%s)\n", stats_path.c_str(), std::strerror(errno));
      return 2;
    }
  }
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  hal::SocketCanConfig cc{};
  std::strncpy(cc.ifname, ifname.c_str(), sizeof cc.ifname - 1);
  // Kernel filters: only the ids the DBC names the ECU as receiver of reach this process.
  if (!hal::socketcan_filters_for(hal::node_bit(hal::NodeId::kEcu), cc)) {
    std::fprintf(stderr, "ecu: the DBC's ECU receive set does not fit %zu filters\n", hal::kSocketCanMaxFilters);
    return 1;
  }
  cc.rx_buffer_bytes = 1 << 21;  // 2 MB: a stall of several cycles at full bus load queues without drops
  hal::SocketCan can;
  if (can.open(cc) != hal::PortStatus::kOk) {
    std::fprintf(stderr, "ecu: cannot open %s (%s)\n", ifname.c_str(), std::strerror(can.stats().last_errno));
    return 1;
  }
  auto core = std::make_unique<ecu::EcuCore>();
  ecu::EcuConfig ecfg;
  ecfg.controller = sf.ctrl;
  ecfg.clock = lockstep ? ecu::EcuClock::kLockstep : ecu::EcuClock::kRealTime;
  ecfg.ego_lateral_m = sf.ctrl.params.game.l_target_m;
  ecfg.mac = &engine;
  if (!ecu::ecu_init(*core, ecfg, lockstep ? 0U : hal::socketcan_now_us())) {
    std::fprintf(stderr, "ecu: controller configuration rejected; sending fallback commands only\n");
  }
  const ecu::RtSetup rt = ecu::rt_setup(prio);
  std::fprintf(stderr, "ecu: %s on %s, controller %s; %s\n", lockstep ? "lockstep" : "real time", ifname.c_str(),
               sil::controller_label(sf.ctrl.kind), ecu::rt_describe(rt).c_str());

  ecu::CycleStats cycles;
  std::uint32_t restarts = 0;
  std::uint32_t reopens = 0;
  // Bus-off or a failed socket: reopen (the receiver's timeouts cover the gap meanwhile).
  auto keep_port = [&](hal::PortStatus last) {
    if (can.state() == hal::CanBusState::kBusOff || last == hal::PortStatus::kIoError ||
        last == hal::PortStatus::kBusOff || last == hal::PortStatus::kClosed) {
      if (can.reopen() == hal::PortStatus::kOk) { ++reopens; }
    }
  };
  auto run_step = [&](double t_s, std::uint64_t now_us, std::uint64_t deadline_ns) {
    const std::uint64_t t0 = ecu::monotonic_ns();
    ecu::ecu_step(*core, t_s, now_us);
    const std::uint64_t t1 = ecu::monotonic_ns();
    const auto exec_us = static_cast<std::uint32_t>((t1 - t0) / 1000U);
    const bool overrun = deadline_ns != 0U && t1 > deadline_ns;
    if (overrun) { ++cycles.overruns; }
    cycles.add(exec_us);
    ecu::EcuTxFrames tx{};
    ecu::ecu_transmit(*core, exec_us, overrun, tx);
    for (int i = 0; i < tx.count; ++i) { static_cast<void>(send_retry(can, tx.frames[i])); }
  };

  const hal::FrameSink sink{core.get(), [](void* self, const hal::CanFrame& f) {
                              static_cast<void>(ecu::ecu_on_frame(*static_cast<ecu::EcuCore*>(self), f));
                            }};
  const std::uint64_t start = ecu::monotonic_ns();
  if (lockstep) {
    std::uint64_t last_frame = start;
    bool done = false;
    while (!done && g_stop == 0) {
      pollfd p{can.fd(), POLLIN, 0};
      static_cast<void>(::poll(&p, 1, 100));
      hal::CanFrame f{};
      hal::PortStatus st = hal::PortStatus::kOk;
      while (!done && (st = can.receive(f)) == hal::PortStatus::kOk) {
        last_frame = ecu::monotonic_ns();
        f.timestamp_us = static_cast<std::uint64_t>(core->expected_step) * 100000U;  // lockstep time base
        switch (ecu::ecu_on_frame(*core, f)) {
          case ecu::EcuEvent::kStep: run_step(0.1 * core->sync_step, f.timestamp_us, 0U); break;
          case ecu::EcuEvent::kReset: {
            // Re-initialise and answer with a (mode Inactive) output + heartbeat: the SIL's handshake.
            static_cast<void>(ecu::ecu_init(*core, ecfg, 0U));
            ++restarts;
            ecu::EcuTxFrames tx{};
            ecu::ecu_transmit(*core, 0U, false, tx);
            for (int i = 0; i < tx.count; ++i) { static_cast<void>(send_retry(can, tx.frames[i])); }
            break;
          }
          case ecu::EcuEvent::kStop: done = true; break;
          case ecu::EcuEvent::kNone: break;
        }
      }
      keep_port(st);
      if (static_cast<double>(ecu::monotonic_ns() - last_frame) * 1e-9 > idle_timeout_s) {
        std::fprintf(stderr, "ecu: no frame for %.1f s, stopping\n", idle_timeout_s);
        break;
      }
    }
  } else {
    const std::uint64_t tick = 10000000ULL;
    for (std::uint64_t j = 0; g_stop == 0; ++j) {
      const std::uint64_t deadline = start + j * tick;
      if (duration_s > 0.0 && static_cast<double>(deadline - start) * 1e-9 >= duration_s) { break; }
      ecu::sleep_until_ns(deadline);
      const std::uint64_t late = ecu::monotonic_ns() - deadline;
      if (late / 1000U > cycles.max_lateness_us) { cycles.max_lateness_us = late / 1000U; }
      // Drain the socket: batches of recvmmsg until it is empty, at most kSocketCanMaxBatches.
      const std::uint64_t d0 = ecu::monotonic_ns();
      const hal::DrainResult d = can.drain(sink);
      cycles.add_drain(d.frames, d.batches, d.limited, (ecu::monotonic_ns() - d0) / 1000U);
      keep_port(d.status);
      if (j % 10U == 0U) { run_step(0.1 * static_cast<double>(j / 10U), hal::socketcan_now_us(), deadline + 10U * tick); }
      // Missed drain ticks are skipped (absolute schedule kept; the next drain takes their frames).
      // A control tick is never skipped while its 100 ms period lasts: it runs late, and counts as
      // an overrun only if it ends after its deadline; one whose whole period passed is skipped
      // and is an overrun.
      const std::uint64_t now = ecu::monotonic_ns();
      while (now > start + (j + 1U) * tick + tick) {
        const std::uint64_t next = j + 1U;
        if (next % 10U == 0U) {
          if (now < start + (next + 10U) * tick) { break; }  // still inside its period: run it late
          ++cycles.overruns;
          ++core->stats.overruns;  // reported on the next Heartbeat
        }
        ++j;
      }
    }
  }
  double med = 0.0, p99 = 0.0, worst = 0.0;
  cycles.summary(med, p99, worst);
  const ecu::EcuStats& s = core->stats;
  const hal::RejectCounters& r = core->rx.rejects;
  std::printf("ecu summary: steps=%u normal=%u degraded=%u fallback=%u qp_failed=%u state_changes=%u "
              "exec_median_us=%.0f exec_p99_us=%.0f exec_worst_us=%.0f overruns=%u max_lateness_us=%llu "
              "accepted=%u rejected=%u timeouts=%u lost=%u sync_gaps=%u resets=%u reopens=%u rt=\"%s\"\n",
              s.steps, s.normal_steps, s.degraded_steps, s.fallback_steps, s.qp_failed_steps, s.state_changes, med,
              p99, worst, cycles.overruns, static_cast<unsigned long long>(cycles.max_lateness_us), s.accepted,
              hal::rejected_frames(r), r.timeout, r.lost_frames, s.sync_gaps, restarts, reopens, ecu::rt_describe(rt).c_str());
  if (!lockstep) {
    // Receive path per 10 ms tick, kernel drops, and which messages went INVALID (DBC order).
    const hal::SocketCanStats& cs = can.stats();
    std::printf(
        "ecu rx: ticks=%llu frames=%llu frames_per_tick_mean=%.2f frames_per_tick_max=%llu "
        "batches_per_tick_max=%llu max_batch=%llu reads=%llu limited_ticks=%llu drain_us_max=%llu "
        "kernel_drops=%llu rcvbuf=%d io_errors=%llu invalid_events=",
        static_cast<unsigned long long>(cycles.rx_ticks), static_cast<unsigned long long>(cycles.rx_frames),
        cycles.rx_ticks == 0U ? 0.0 : static_cast<double>(cycles.rx_frames) / static_cast<double>(cycles.rx_ticks),
        static_cast<unsigned long long>(cycles.rx_frames_max), static_cast<unsigned long long>(cycles.rx_batches_max),
        static_cast<unsigned long long>(cs.rx_max_batch), static_cast<unsigned long long>(cs.rx_reads),
        static_cast<unsigned long long>(cycles.rx_limited_ticks),
        static_cast<unsigned long long>(cycles.rx_drain_us_max), static_cast<unsigned long long>(cs.rx_kernel_drops),
        cs.rx_buffer_bytes, static_cast<unsigned long long>(cs.io_errors));
    const char* sep = "";
    for (std::size_t i = 0; i < hal::kNumMessages; ++i) {
      if (core->rx.msgs[i].invalid_events == 0U) { continue; }
      std::printf("%s%s:%u", sep, hal::kMessages[i].name, core->rx.msgs[i].invalid_events);
      sep = ",";
    }
    std::printf("%s\n", *sep == '\0' ? "none" : "");
  }
  if (stats_file != nullptr) {
    std::fprintf(stats_file, "steps=%u\nexec_median_us=%.0f\nexec_p99_us=%.0f\nexec_worst_us=%.0f\noverruns=%u\nrejected=%u\n",
                 s.steps, med, p99, worst, cycles.overruns, hal::rejected_frames(r));
    const bool bad = std::ferror(stats_file) != 0;
    if (std::fclose(stats_file) != 0 || bad) {
      std::fprintf(stderr, "ecu: --stats: writing '%s' failed\n", stats_path.c_str());
      return 1;
    }
  }
  return 0;
}
