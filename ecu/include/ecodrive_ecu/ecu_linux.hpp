#pragma once
// Linux side of the ECU runtime: CLOCK_MONOTONIC absolute deadlines, SCHED_FIFO / mlockall when
// permitted, per-cycle execution-time statistics.

#include <cstdint>
#include <string>
#include <vector>

namespace ecodrive::ecu {

/// Current CLOCK_MONOTONIC time [ns].
std::uint64_t monotonic_ns();
/// Sleep until the absolute CLOCK_MONOTONIC time t_ns (clock_nanosleep TIMER_ABSTIME, EINTR-safe).
void sleep_until_ns(std::uint64_t t_ns);

/// Outcome of the real-time setup (each part is optional: reported, never fatal).
struct RtSetup {
  bool fifo = false;      ///< SCHED_FIFO set
  bool locked = false;    ///< mlockall(MCL_CURRENT | MCL_FUTURE) succeeded
  int fifo_errno = 0;     ///< errno of sched_setscheduler when it failed
  int lock_errno = 0;     ///< errno of mlockall when it failed
};
/// Try SCHED_FIFO at `priority` and mlockall; report what worked.
RtSetup rt_setup(int priority);
/// One-line description of an RtSetup.
std::string rt_describe(const RtSetup& r);

/// Execution times of the control steps [us] and overruns of a run.
struct CycleStats {
  std::vector<std::uint32_t> exec_us;  ///< one per control step
  std::uint32_t overruns = 0;          ///< cycles that ended after their deadline or were skipped
  std::uint64_t max_lateness_us = 0;   ///< largest wake-up lateness after a deadline
  std::uint64_t rx_ticks = 0;          ///< receive drains (one per 10 ms tick)
  std::uint64_t rx_frames = 0;         ///< frames drained in all ticks
  std::uint64_t rx_frames_max = 0;     ///< most frames one tick drained
  std::uint64_t rx_batches = 0;        ///< batched reads that returned frames, all ticks
  std::uint64_t rx_batches_max = 0;    ///< most batched reads in one tick
  std::uint64_t rx_limited_ticks = 0;  ///< ticks whose drain stopped at its batch bound
  std::uint64_t rx_drain_us_max = 0;   ///< longest drain of one tick (frames handled included) [us]
  /// Record one cycle.
  void add(std::uint32_t us) { exec_us.push_back(us); }
  /// Record one tick's drain: frames, batched reads, whether the bound stopped it, its duration [us].
  void add_drain(std::uint64_t frames, std::uint64_t batches, bool limited, std::uint64_t us) {
    ++rx_ticks;
    rx_frames += frames;
    rx_batches += batches;
    rx_frames_max = frames > rx_frames_max ? frames : rx_frames_max;
    rx_batches_max = batches > rx_batches_max ? batches : rx_batches_max;
    rx_drain_us_max = us > rx_drain_us_max ? us : rx_drain_us_max;
    if (limited) { ++rx_limited_ticks; }
  }
  /// Median, 99th percentile and worst execution time [us] (0 if empty).
  void summary(double& median, double& p99, double& worst) const;
};

}  // namespace ecodrive::ecu
