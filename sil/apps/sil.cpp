// The SIL harness: the virtual vehicle, the cut-in agent and the traffic of a scenario file on a
// CAN bus with the ECU.
//
//   sil --scenario FILE [--controller ovm|eco|cutin] [--bus inproc|none | --can IFNAME]
//       [--clock lockstep|realtime] [--faults SPEC] [--steps N] [--csv FILE] [--candump FILE]
//       [--ecu-timeout S] [--seed N] [--pace-ms MS]
//   sil --tables [--seeds N] [--preset paper_fit|paper_literal]
//
// --bus inproc (default): ECU core and SIL in this process on the in-process bus (lockstep:
// deterministic, as fast as the CPU allows). --bus none: the direct in-process loop
// (sil::run_closed_loop, no CAN) for comparison. --can IFNAME: SocketCAN, the ECU is the `ecu`
// process on the same interface (start it first, with the same --lockstep choice); --pace-ms
// gives each lockstep step at least that much wall time, --ecu-timeout how long a step waits for
// the ECU's answer (then the vehicle falls back on its own for that step).
// Prints one "result ..." line (energy, min headway, overlaps, frames, frames/s).
#include <poll.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <cstring>
#include <memory>
#include <string>
#include <vector>

#include "ecodrive_ecu/ecu_linux.hpp"
#include "ecodrive_hal_linux/candump_file.hpp"
#include "ecodrive_hal_linux/key_file.hpp"
#include "ecodrive_hal_linux/socketcan.hpp"
#include "ecodrive_sil_can/can_loop.hpp"
#include "ecodrive_tools/cli.hpp"
#include "ecodrive_tools/parse_number.hpp"

namespace {

using namespace ecodrive;

constexpr int kMaxSteps = 1000000;  // the scenario file's cap on `steps`
constexpr const char* kUsage =
    "usage: sil --scenario FILE [--controller ovm|eco|cutin] [--bus inproc|none | --can IFNAME]\n"
    "           [--clock lockstep|realtime] [--faults SPEC] [--steps N] [--csv FILE] [--candump FILE]\n"
    "           [--ecu-timeout S] [--seed N] [--pace-ms MS] [--key FILE]\n"
    "       sil --tables [--seeds N] [--preset paper_fit|paper_literal]\n"
    "       sil --help\n"
    "\n"
    "options:\n"
    "  --scenario FILE   scenario file (a regular file; sil/scenarios/)\n"
    "  --controller C    ovm, eco or cutin (default: the scenario's)\n"
    "  --bus B           inproc (default: ECU core on the in-process CAN bus) or none (direct loop,\n"
    "                    no CAN; --faults, --candump, --clock realtime are then rejected)\n"
    "  --can IFNAME      SocketCAN interface (fewer than 16 characters); the ECU is the `ecu` process\n"
    "  --clock C         lockstep (default) or realtime\n"
    "  --faults SPEC     fault spec (overrides the scenario's `faults`)\n"
    "  --steps N         run length, an integer in [1, 1000000] (default: the scenario's)\n"
    "  --csv FILE        write the samples to FILE\n"
    "  --candump FILE    write the bus traffic as a candump log to FILE\n"
    "  --ecu-timeout S   seconds a lockstep step waits for the ECU (--can), in (0, 3600] (default 2)\n"
    "  --seed N          scenario seed, an integer in [0, 2^63-1]\n"
    "  --pace-ms MS      minimum wall time per lockstep step (--can), in [0, 60000] (default 0)\n"
    "  --key FILE        SecOC AES-128 key file shared with the ecu process (32 hex digits;\n"
    "                    sil/keys/secoc_test.key is a test key); required with --can; inproc\n"
    "                    without it uses a random key of the run\n"
    "  --tables          the paper's tables, direct vs in-process CAN path\n"
    "  --seeds N         cut-in seeds for --tables, an integer in [1, 1000] (default 10)\n"
    "  --preset P        model preset for --tables: paper_fit (default) or paper_literal\n"
    "  --help            print this text and exit 0\n"
    "\n"
    "Files are written only at the paths given with --csv and --candump.\n"
    "exit status: 0 run done, 1 run failed, 2 usage or input error, 3 the run had overlaps\n";

int usage_error(const std::string& msg) {
  std::fprintf(stderr, "sil: %s\nrun 'sil --help' for the options\n", msg.c_str());
  return 2;
}

hal::PortStatus send_retry(hal::SocketCan& can, const hal::CanFrame& f) {
  hal::PortStatus st = can.send(f);
  for (int i = 0; i < 200 && st == hal::PortStatus::kWouldBlock; ++i) {
    ecu::sleep_until_ns(ecu::monotonic_ns() + 200000U);
    st = can.send(f);
  }
  return st;
}

struct SocketRun {
  std::uint64_t frames = 0;
  std::uint32_t send_failures = 0;
  std::uint32_t ecu_timeouts = 0;  // lockstep steps without an answer
  std::uint32_t rx_rejected = 0;   // frames from the ECU the vehicle's receiver rejected
  // Real time: the SIL's own 10 ms ticks (a late SIL delays the ECU's inputs, not the ECU).
  std::uint64_t ticks = 0;             // ticks run
  std::uint64_t late_max_us = 0;       // largest wake-up lateness after a tick's deadline
  std::uint64_t late_ticks = 0;        // ticks woken more than 5 ms late
  std::uint64_t tick_work_max_us = 0;  // longest tick: receive, vehicle step, sensor and babble frames
  std::uint64_t sensor_skips = 0;      // sensor frames (EgoState or the object list) skipped: tick too late
};

// The SIL over SocketCAN (the ECU is another process).
bool run_socketcan(const silcan::ScenarioFile& sf, const std::string& ifname, bool realtime,
                   const silcan::FaultConfig& faults, const std::string& candump, double ecu_timeout_s, double pace_ms,
                   const hal::MacEngine* mac, sil::RunResult& out, silcan::VehicleStats& vstats,
                   silcan::FaultStats& fstats, SocketRun& sr, std::string& error) {
  hal::SocketCanConfig cc{};
  std::strncpy(cc.ifname, ifname.c_str(), sizeof cc.ifname - 1);
  // Kernel filters: only the ids the DBC names the SIL's nodes (vehicle, fusion, SIL) receivers of.
  if (!hal::socketcan_filters_for(silcan::kSilNodes, cc)) {
    error = "the DBC's SIL receive set does not fit the socket's filters";
    return false;
  }
  hal::SocketCan can;
  if (can.open(cc) != hal::PortStatus::kOk) {
    error = "cannot open " + ifname + " (" + std::strerror(can.stats().last_errno) + ")";
    return false;
  }
  hal::CandumpWriter log;
  const bool logging = !candump.empty();
  if (logging && !log.open(candump.c_str())) {
    error = "cannot open the candump log " + candump;
    return false;
  }
  auto node = std::make_unique<silcan::VehicleNode>();
  if (!silcan::node_init(*node, sf.sc, sf.ctrl.kind, !realtime, mac, error)) { return false; }
  silcan::FaultInjector fi;
  silcan::faults_init(fi, faults, mac);
  auto put = [&](const hal::CanFrame& f0) {
    hal::CanFrame f = f0;
    f.timestamp_us = hal::socketcan_now_us();  // log time: just before the write
    if (send_retry(can, f) != hal::PortStatus::kOk) {
      ++sr.send_failures;
      return;
    }
    ++sr.frames;
    if (logging) { static_cast<void>(log.write(f, ifname.c_str())); }
  };
  auto take = [&](std::uint64_t stamp_us) {
    hal::CanFrame f{};
    int n = 0;
    while (can.receive(f) == hal::PortStatus::kOk) {
      if (logging) { static_cast<void>(log.write(f, ifname.c_str())); }
      if (stamp_us != 0U) { f.timestamp_us = stamp_us; }
      silcan::node_on_frame(*node, f);
      ++n;
    }
    return n;
  };
  auto sensors = [&](int k, std::uint64_t t_us, unsigned which, bool release) {
    std::vector<hal::CanFrame> raw;
    std::vector<silcan::TaggedFrame> batch;
    node->nan_ego_speed = silcan::fault_window(k, fi.cfg.nan_from, fi.cfg.nan_steps);
    silcan::node_sensor_frames(*node, t_us, which, raw);
    for (const hal::CanFrame& f : raw) { silcan::faults_apply(fi, k, f, batch); }
    if (release) { silcan::faults_release(fi, k, batch); }
    silcan::faults_babble(fi, k, t_us, batch);
    for (const silcan::TaggedFrame& tf : batch) { put(tf.frame); }
  };
  if (!realtime) {
    // Handshake: SilSync Reset every 50 ms until the ECU answers (it re-initialises and replies).
    bool up = false;
    const std::uint64_t hs_end = ecu::monotonic_ns() + static_cast<std::uint64_t>((ecu_timeout_s + 8.0) * 1e9);
    while (!up && ecu::monotonic_ns() < hs_end) {
      const std::uint32_t hb0 = node->rx.inputs.heartbeat.updates;
      put(silcan::node_sync_frame(*node, hal::SyncCmd::kReset, 0U, 0U));
      const std::uint64_t until = ecu::monotonic_ns() + 50000000ULL;
      while (ecu::monotonic_ns() < until && node->rx.inputs.heartbeat.updates == hb0) {
        pollfd p{can.fd(), POLLIN, 0};
        static_cast<void>(::poll(&p, 1, 10));
        take(0U);
      }
      up = node->rx.inputs.heartbeat.updates != hb0;
    }
    if (!up) {
      error = "no ECU answers on " + ifname + " (start `ecu --can " + ifname + " --lockstep` first)";
      return false;
    }
    // Let answers to Resets still in flight arrive (200 ms), then restart the vehicle side's view
    // so the handshake's frames count for nothing.
    const std::uint64_t settle = ecu::monotonic_ns() + 200000000ULL;
    while (ecu::monotonic_ns() < settle) {
      pollfd p{can.fd(), POLLIN, 0};
      static_cast<void>(::poll(&p, 1, 10));
      take(0U);
    }
    hal::receiver_init(node->rx, node->rx.config, 0U);
    node->last_output_updates = 0U;
    const std::uint64_t pace_start = ecu::monotonic_ns();
    for (int k = 0; k < sf.sc.steps; ++k) {
      const auto t_us = static_cast<std::uint64_t>(k) * 100000U;
      if (pace_ms > 0.0) { ecu::sleep_until_ns(pace_start + static_cast<std::uint64_t>(k * pace_ms * 1e6)); }
      sensors(k, t_us, 3U, true);
      const std::uint32_t hb0 = node->rx.inputs.heartbeat.updates;
      put(silcan::node_sync_frame(*node, hal::SyncCmd::kStep, static_cast<std::uint32_t>(k), t_us));
      // Wait for the ECU's answer (ControllerOutput then Heartbeat) to this step.
      const std::uint64_t give_up = ecu::monotonic_ns() + static_cast<std::uint64_t>(ecu_timeout_s * 1e9);
      while (node->rx.inputs.heartbeat.updates == hb0 && ecu::monotonic_ns() < give_up) {
        pollfd p{can.fd(), POLLIN, 0};
        static_cast<void>(::poll(&p, 1, 20));
        take(t_us);
      }
      if (node->rx.inputs.heartbeat.updates == hb0) { ++sr.ecu_timeouts; }
      silcan::node_step(*node, t_us);
    }
    put(silcan::node_sync_frame(*node, hal::SyncCmd::kStop, static_cast<std::uint32_t>(sf.sc.steps), 0U));
  } else {
    const std::uint64_t tick = 10000000ULL;
    const std::uint64_t start = ecu::monotonic_ns();
    const std::uint64_t t0_us = hal::socketcan_now_us();
    int k = 0;
    std::uint64_t last_ego_us = 0, last_obj_us = 0;
    const std::uint64_t ego_half_us = hal::message_spec(hal::MessageIndex::kEgoState).cycle_ms * 500ULL;
    const std::uint64_t obj_half_us = hal::message_spec(hal::MessageIndex::kObject_0).cycle_ms * 500ULL;
    for (std::uint64_t j = 0; !silcan::node_done(*node); ++j) {
      ecu::sleep_until_ns(start + j * tick);
      const std::uint64_t woke = ecu::monotonic_ns();
      const std::uint64_t late_us = (woke - (start + j * tick)) / 1000U;
      sr.late_max_us = std::max(sr.late_max_us, late_us);
      if (late_us > 5000U) { ++sr.late_ticks; }
      ++sr.ticks;
      const std::uint64_t t_us = hal::socketcan_now_us() - t0_us;
      take(0U);
      if (j % 10U == 0U && j >= 10U) {
        hal::receiver_update(node->rx, hal::socketcan_now_us());
        silcan::node_step(*node, hal::socketcan_now_us());
        node->step_start_us = t_us;
        k = node->world.k;
      }
      const unsigned due = ((j % 2U == 0U) ? 1U : 0U) | ((j % 5U == 0U) ? 2U : 0U);
      // A well-behaved sender: a tick run late (the SIL descheduled) never sends a message less
      // than half its cycle after the previous one (the ECU would take it for a second sender,
      // "too early"); that frame is skipped instead (a loss the receiver's timeout covers).
      const std::uint64_t now_us = hal::socketcan_now_us();
      unsigned which = due;
      if ((due & 1U) != 0U && last_ego_us != 0U && now_us - last_ego_us < ego_half_us) {
        which &= ~1U;
        ++sr.sensor_skips;
      }
      if ((due & 2U) != 0U && last_obj_us != 0U && now_us - last_obj_us < obj_half_us) {
        which &= ~2U;
        ++sr.sensor_skips;
      }
      if ((which & 1U) != 0U) { last_ego_us = now_us; }
      if ((which & 2U) != 0U) { last_obj_us = now_us; }
      if (due != 0U) { sensors(k, t_us, which, j % 10U == 0U); }
      sr.tick_work_max_us = std::max(sr.tick_work_max_us, (ecu::monotonic_ns() - woke) / 1000U);
    }
  }
  silcan::node_finish(*node);
  if (logging && (!log.flush() || log.failed() > 0U)) {
    error = "writing the candump log failed";
    return false;
  }
  out = node->result;
  out.energy = node->world.plant.energy_j_per_kg;
  vstats = node->stats;
  sr.rx_rejected = hal::rejected_frames(node->rx.rejects);
  fstats = fi.stats;
  return true;
}

// --tables: the paper's tables direct (sil::run_closed_loop) and through the in-process CAN path,
// side by side with the difference; machine-readable "row" lines for tools/run_sil_vcan.sh.
int print_tables(int seeds, const std::string& preset) {
  const ModelParams params = (preset == "paper_literal") ? paper_literal() : paper_fit();
  const sil::Runner direct = sil::direct_runner();
  const sil::Runner can = silcan::can_runner();
  std::string error;
  std::vector<sil::TableEntry> nd, nc;
  if (!sil::no_cutin_table(params, nd, error, direct) || !sil::no_cutin_table(params, nc, error, can)) {
    std::fprintf(stderr, "sil: %s\n", error.c_str());
    return 1;
  }
  double max_abs = 0.0, max_rel = 0.0;
  std::printf("Energy without cut-in [J/kg] (table tab:energy_results_no_cut_in), direct vs CAN path (in-process bus)\n");
  std::printf("%-12s %-30s %10s %10s %9s %8s\n", "controller", "case", "direct", "CAN", "diff", "diff %");
  for (std::size_t i = 0; i < nd.size(); ++i) {
    const double d = nd[i].run.energy, c = nc[i].run.energy;
    max_abs = std::max(max_abs, std::fabs(c - d));
    max_rel = std::max(max_rel, std::fabs(c - d) / std::fabs(d));
    std::printf("%-12s %-30s %10.3f %10.3f %+9.4f %+8.3f\n", nd[i].controller.c_str(), nd[i].case_name.c_str(), d, c,
                c - d, 100.0 * (c - d) / d);
  }
  for (const double s0 : {sil::kCutinFrontS0, sil::kCutinBehindS0}) {
    std::vector<sil::CutinTableEntry> cd, cc;
    const bool front = s0 == sil::kCutinFrontS0;
    const int n = front ? seeds : 1;
    const bool ok = front ? (sil::cutin_table(params, n, cd, error, direct) && sil::cutin_table(params, n, cc, error, can))
                          : (sil::cutin_behind_runs(params, cd, error, direct) &&
                             sil::cutin_behind_runs(params, cc, error, can));
    if (!ok) {
      std::fprintf(stderr, "sil: %s\n", error.c_str());
      return 1;
    }
    std::printf("\nEnergy with a cut-in vehicle %s, s1(0) = %.0f m, iota = 0.6 s, %d seed(s) [J/kg]: mean / std\n",
                front ? "in front" : "from behind", s0, n);
    std::printf("%-12s %-9s %17s %17s %9s %8s %9s %9s\n", "controller", "role", "direct", "CAN", "diff", "diff %",
                "min h CAN", "overlaps");
    for (std::size_t i = 0; i < cd.size(); ++i) {
      const double d = cd[i].mean, c = cc[i].mean;
      max_abs = std::max(max_abs, std::fabs(c - d));
      max_rel = std::max(max_rel, std::fabs(c - d) / std::fabs(d));
      std::printf("%-12s %-9s %8.3f / %6.3f %8.3f / %6.3f %+9.4f %+8.3f %9.2f %4d/%-4d\n", cd[i].controller.c_str(),
                  cd[i].role == 0 ? "leader" : "follower", d, cd[i].stddev, c, cc[i].stddev, c - d, 100.0 * (c - d) / d,
                  cc[i].min_headway, cc[i].overlap_runs, cd[i].overlap_runs);
    }
  }
  std::printf("\nlargest difference CAN - direct: %.4f J/kg (%.3f %%)\n", max_abs, 100.0 * max_rel);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  namespace tools = ecodrive::tools;
  std::string scenario_path, controller, bus = "inproc", ifname, clock = "lockstep", faults_text, csv, candump,
                                         key_path;
  int steps = -1;
  double ecu_timeout_s = 2.0, pace_ms = 0.0;
  bool faults_given = false, tables = false, seeds_given = false, preset_given = false, bus_given = false;
  bool ecu_timeout_given = false, pace_given = false, scen_opts = false;
  int seeds = 10;
  std::string preset = "paper_fit";
  std::int64_t seed = -1;
  std::string err;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    std::string v;
    auto value = [&]() { return tools::option_value(argc, argv, i, v, err); };
    auto number_error = [&](tools::ParseError e, const char* range) {
      err = tools::describe_parse_error(a, e, v) + " (" + range + ")";
      return false;
    };
    bool ok = true;
    if (a == "--help" || a == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (a == "--tables") { tables = true; }
    else if (a == "--seeds") {
      seeds_given = true;
      ok = value();
      if (ok) {
        const auto e = tools::parse_int<int>(v, seeds, 1, 1000);
        if (e != tools::ParseError::kOk) { ok = number_error(e, "an integer in [1, 1000]"); }
      }
    } else if (a == "--preset") {
      preset_given = true;
      ok = value();
      if (ok && v != "paper_fit" && v != "paper_literal") {
        err = "--preset: expected paper_fit or paper_literal, not '" + v + "'";
        ok = false;
      }
      if (ok) { preset = v; }
    } else if (a == "--scenario") { scen_opts = true; ok = value(); scenario_path = v; }
    else if (a == "--controller") { scen_opts = true; ok = value(); controller = v; }
    else if (a == "--bus") {
      scen_opts = true;
      ok = value();
      if (ok && v != "inproc" && v != "none") {
        err = "--bus: expected inproc or none, not '" + v + "' (SocketCAN: --can IFNAME)";
        ok = false;
      }
      if (ok && bus == "can") {
        err = "--bus and --can: choose one transport";
        ok = false;
      }
      bus = v;
      bus_given = true;
    } else if (a == "--can") {
      scen_opts = true;
      ok = value();
      if (ok && bus_given) {
        err = "--bus and --can: choose one transport";
        ok = false;
      }
      if (ok && (v.empty() || v.size() >= 16)) {
        err = "--can: interface name must have 1 to 15 characters, not '" + v + "'";
        ok = false;
      }
      ifname = v;
      bus = "can";
    } else if (a == "--clock") {
      scen_opts = true;
      ok = value();
      if (ok && v != "lockstep" && v != "realtime") {
        err = "--clock: expected lockstep or realtime, not '" + v + "'";
        ok = false;
      }
      clock = v;
    } else if (a == "--faults") { scen_opts = true; ok = value(); faults_text = v; faults_given = true; }
    else if (a == "--steps") {
      scen_opts = true;
      ok = value();
      if (ok) {
        const auto e = tools::parse_int<int>(v, steps, 1, kMaxSteps);
        if (e != tools::ParseError::kOk) { ok = number_error(e, "an integer in [1, 1000000]"); }
      }
    } else if (a == "--csv") { scen_opts = true; ok = value(); csv = v; }
    else if (a == "--candump") { scen_opts = true; ok = value(); candump = v; }
    else if (a == "--ecu-timeout") {
      scen_opts = true;
      ecu_timeout_given = true;
      ok = value();
      if (ok) {
        const auto e = tools::parse_double(v, ecu_timeout_s, 0.0, 3600.0);
        if (e != tools::ParseError::kOk) { ok = number_error(e, "seconds in (0, 3600]"); }
        else if (ecu_timeout_s <= 0.0) { ok = number_error(tools::ParseError::kOutOfRange, "seconds in (0, 3600]"); }
      }
    } else if (a == "--key") {
      scen_opts = true;
      ok = value();
      key_path = v;
    } else if (a == "--seed") {
      scen_opts = true;
      ok = value();
      if (ok) {
        const auto e = tools::parse_int<std::int64_t>(v, seed, 0, INT64_MAX);
        if (e != tools::ParseError::kOk) { ok = number_error(e, "an integer in [0, 2^63-1]"); }
      }
    } else if (a == "--pace-ms") {
      scen_opts = true;
      pace_given = true;
      ok = value();
      if (ok) {
        const auto e = tools::parse_double(v, pace_ms, 0.0, 60000.0);
        if (e != tools::ParseError::kOk) { ok = number_error(e, "milliseconds in [0, 60000]"); }
      }
    } else if (!a.empty() && a[0] == '-') {
      err = "unknown option '" + a + "'";
      ok = false;
    } else {
      err = "unexpected argument '" + a + "'";
      ok = false;
    }
    if (!ok) { return usage_error(err); }
  }
  if (tables) {
    if (scen_opts) { return usage_error("--tables takes only --seeds and --preset"); }
    return print_tables(seeds, preset);
  }
  if (seeds_given || preset_given) { return usage_error("--seeds and --preset go with --tables only"); }
  if (scenario_path.empty()) { return usage_error("no --scenario FILE given"); }
  if (bus == "none" && (faults_given || !candump.empty() || clock == "realtime")) {
    return usage_error("--bus none is the direct loop without CAN: --faults, --candump and --clock realtime need a bus");
  }
  if (bus != "can" && (ecu_timeout_given || pace_given)) {
    return usage_error("--ecu-timeout and --pace-ms go with --can only");
  }
  silcan::ScenarioFile sf;
  std::string error;
  if (!silcan::load_scenario_file(scenario_path, sf, error)) {
    std::fprintf(stderr, "sil: %s\n", error.c_str());
    return 2;
  }
  if (!controller.empty() && !silcan::parse_controller_kind(controller, sf.ctrl.kind)) {
    std::fprintf(stderr, "sil: unknown controller '%s' (ovm, eco, cutin)\n", controller.c_str());
    return 2;
  }
  if (steps > 0) { sf.sc.steps = steps; }
  if (bus == "none" && !faults_given && !sf.faults.empty()) {
    std::fprintf(stderr, "sil: note: --bus none ignores the scenario's faults '%s' (no CAN bus)\n", sf.faults.c_str());
  }
  if (seed >= 0) { sf.sc.seed = static_cast<std::uint64_t>(seed); }
  silcan::FaultConfig faults;
  if (!silcan::parse_faults(faults_given ? faults_text : sf.faults, faults, error)) {
    std::fprintf(stderr, "sil: %s\n", error.c_str());
    return 2;
  }
  if (bus == "can" && key_path.empty()) {
    return usage_error("--can needs --key FILE (the SecOC key shared with the ecu process)");
  }
  if (bus == "none" && !key_path.empty()) { return usage_error("--key goes with a bus"); }
  hal::ScopedMac mac;
  hal::MacEngine engine{};
  const hal::MacEngine* mac_ptr = nullptr;
  if (!key_path.empty()) {
    std::string key_error;
    if (!hal::load_key_mac(key_path.c_str(), mac.mac, key_error)) {
      std::fprintf(stderr, "sil: %s\n", key_error.c_str());
      return 2;
    }
    engine = hal::mbedtls_mac_engine(mac.mac);
    mac_ptr = &engine;
  }
  const bool realtime = clock == "realtime";
  sil::RunResult run;
  std::uint64_t frames = 0;
  double wall = 0.0;
  std::string extra;
  const std::uint64_t w0 = ecu::monotonic_ns();
  if (bus == "none") {
    if (!sil::run_closed_loop(sf.sc, sf.ctrl, run, error)) {
      std::fprintf(stderr, "sil: %s\n", error.c_str());
      return 1;
    }
  } else if (bus == "inproc") {
    if (realtime) {
      const ecu::RtSetup rt = ecu::rt_setup(50);
      std::fprintf(stderr, "sil: real-time clock on the in-process bus; %s\n", ecu::rt_describe(rt).c_str());
    }
    silcan::CanRunOptions opt;
    opt.faults = faults;
    opt.candump_path = candump;
    opt.realtime = realtime;
    opt.mac = mac_ptr;
    silcan::CanRunReport rep;
    if (!silcan::run_can_inproc(sf.sc, sf.ctrl, opt, run, rep, error)) {
      std::fprintf(stderr, "sil: %s\n", error.c_str());
      return 1;
    }
    frames = rep.bus_frames;
    double med = 0.0, p99 = 0.0, worst = 0.0;
    ecu::CycleStats cs;
    cs.exec_us = rep.exec_us;
    cs.summary(med, p99, worst);
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  " ecu_steps=%u ecu_normal=%u ecu_degraded=%u ecu_fallback=%u exec_median_us=%.0f exec_p99_us=%.0f "
                  "exec_worst_us=%.0f overruns=%u max_lateness_us=%llu rx_rejected=%u rx_timeouts=%u rx_lost=%u "
                  "port_drops=%llu cmd_missing=%u restarts=%u",
                  rep.ecu.steps, rep.ecu.normal_steps, rep.ecu.degraded_steps, rep.ecu.fallback_steps, med, p99, worst,
                  rep.overruns, static_cast<unsigned long long>(rep.max_lateness_us),
                  hal::rejected_frames(rep.ecu_rejects), rep.ecu_rejects.timeout, rep.ecu_rejects.lost_frames,
                  static_cast<unsigned long long>(rep.ecu_port.dropped), rep.vehicle.commands_missing, rep.ecu_restarts);
    extra = buf;
  } else {
    silcan::VehicleStats vs;
    silcan::FaultStats fs;
    SocketRun sr;
    if (!run_socketcan(sf, ifname, realtime, faults, candump, ecu_timeout_s, pace_ms, mac_ptr, run, vs, fs, sr,
                       error)) {
      std::fprintf(stderr, "sil: %s\n", error.c_str());
      return 1;
    }
    frames = sr.frames;
    if (realtime) {
      std::fprintf(stderr,
                   "sil rt: ticks=%llu late_max_us=%llu late_ticks_over_5ms=%llu tick_work_max_us=%llu "
                   "sensor_skips=%llu babbled=%u\n",
                   static_cast<unsigned long long>(sr.ticks), static_cast<unsigned long long>(sr.late_max_us),
                   static_cast<unsigned long long>(sr.late_ticks), static_cast<unsigned long long>(sr.tick_work_max_us),
                   static_cast<unsigned long long>(sr.sensor_skips), fs.babbled);
    }
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  " cmd_missing=%u ecu_timeouts=%u send_failures=%u max_step_time_us=%u ecu_fallback_cmds=%u "
                  "own_fallback=%u second_source=%u ecu_second_source=%u last_overruns=%u rx_rejected=%u "
                  "mac_failures=%u stale_freshness=%u ecu_mac_failures=%u",
                  vs.commands_missing, sr.ecu_timeouts, sr.send_failures, vs.max_step_time_us, vs.ecu_fallback_steps,
                  vs.own_fallback_steps, vs.second_source, vs.ecu_second_source, vs.last_overruns, sr.rx_rejected,
                  vs.mac_failures, vs.stale_freshness, static_cast<unsigned>(vs.ecu_mac_failures));
    extra = buf;
  }
  wall = static_cast<double>(ecu::monotonic_ns() - w0) * 1e-9;
  if (!csv.empty() && !sil::write_csv(run, csv)) {
    std::fprintf(stderr, "sil: cannot write %s\n", csv.c_str());
    return 1;
  }
  const double fps = (wall > 0.0) ? static_cast<double>(frames) / wall : 0.0;
  std::printf("result name=%s controller=%s transport=%s clock=%s steps=%zu energy=%.6f min_headway=%.4f "
              "overlap=%d frames=%llu wall_s=%.3f fps=%.0f%s\n",
              sf.sc.name.c_str(), sil::controller_label(sf.ctrl.kind),
              bus == "can" ? ("socketcan:" + ifname).c_str() : bus.c_str(), realtime ? "realtime" : "lockstep",
              run.samples.size(), run.energy, run.min_headway, run.overlap_samples,
              static_cast<unsigned long long>(frames), wall, fps, extra.c_str());
  return (run.overlap_samples > 0) ? 3 : 0;
}
