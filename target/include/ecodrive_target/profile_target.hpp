#pragma once
// Target side of the step profiler (firmware/include/ecodrive/profile.hpp): CMSDK timer 0 of
// mps2-an500 as a 64-bit tick counter, converted to instructions under qemu -icount shift=10.

#include <cstdint>

#include "ecodrive/profile.hpp"

namespace ecodrive::target {

/// Number of profiled parts (ProfilePart::kCount).
inline constexpr std::uint32_t kProfileParts = static_cast<std::uint32_t>(ProfilePart::kCount);

/// Start the timer (free running, full 32-bit reload) and clear all counts.
void profile_init() noexcept;
/// Clear the per-step counts before a control step.
void profile_step_reset() noexcept;
/// Instructions spent in each part since profile_step_reset() (ticks * 5 / 128, rounded).
void profile_step_counts(std::uint64_t (&instructions)[kProfileParts]) noexcept;
/// Timer ticks since profile_init() (64-bit, wrap-corrected; call at least every 2^32 ticks).
std::uint64_t profile_ticks() noexcept;
/// Calibration: instructions measured around a loop of exactly 2 * loops + 1 instructions
/// (subs/bne, then a mov), which checks the tick-to-instruction conversion under qemu.
std::uint64_t profile_calibrate(std::uint32_t loops) noexcept;
/// Instructions of `ticks` timer ticks under -icount shift=10: 25 MHz / (1 / 1.024 us) = 25.6.
constexpr std::uint64_t ticks_to_instructions(std::uint64_t ticks) {
  return (ticks * 5U + 64U) / 128U;
}

}  // namespace ecodrive::target
