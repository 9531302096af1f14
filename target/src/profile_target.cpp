// Step profiler on the ECU image: ECODRIVE_PROFILE_BEGIN/END land here (profile.hpp).
#include "ecodrive_target/profile_target.hpp"

#include <cstdint>

namespace ecodrive {
namespace {

// CMSDK APB timer 0 of mps2-an500: a 25 MHz down counter.
struct CmsdkTimer {
  volatile std::uint32_t ctrl;    // bit 0: enable
  volatile std::uint32_t value;   // current count
  volatile std::uint32_t reload;  // value loaded when the count reaches 0
  volatile std::uint32_t intstatus;
};
CmsdkTimer* timer0() noexcept { return reinterpret_cast<CmsdkTimer*>(0x40000000U); }

std::uint32_t g_last_value = 0U;                          // timer value at the last read
std::uint64_t g_ticks = 0U;                               // ticks since profile_init
std::uint64_t g_open[target::kProfileParts] = {};         // tick count at the part's BEGIN
std::uint64_t g_spent[target::kProfileParts] = {};        // ticks accumulated this step
std::uint32_t g_depth[target::kProfileParts] = {};        // BEGIN without END yet

std::uint32_t index_of(ProfilePart part) noexcept {
  const auto i = static_cast<std::uint32_t>(part);
  return (i < target::kProfileParts) ? i : static_cast<std::uint32_t>(ProfilePart::kOther);
}

}  // namespace

void profile_begin(ProfilePart part) noexcept {
  const std::uint32_t i = index_of(part);
  if (g_depth[i] == 0U) { g_open[i] = target::profile_ticks(); }
  ++g_depth[i];
}

void profile_end(ProfilePart part) noexcept {
  const std::uint32_t i = index_of(part);
  if (g_depth[i] == 0U) { return; }  // END without BEGIN: ignored, counts stay conservative
  --g_depth[i];
  if (g_depth[i] == 0U) { g_spent[i] += target::profile_ticks() - g_open[i]; }
}

namespace target {

std::uint64_t profile_ticks() noexcept {
  // Down counter with reload 0xffffffff: elapsed ticks are last - now modulo 2^32.
  const std::uint32_t now = timer0()->value;
  g_ticks += static_cast<std::uint64_t>(g_last_value - now);
  g_last_value = now;
  return g_ticks;
}

void profile_init() noexcept {
  timer0()->ctrl = 0U;
  timer0()->reload = 0xFFFFFFFFU;
  timer0()->value = 0xFFFFFFFFU;
  timer0()->ctrl = 1U;
  g_last_value = timer0()->value;
  g_ticks = 0U;
  profile_step_reset();
}

std::uint64_t profile_calibrate(std::uint32_t loops) noexcept {
  const std::uint64_t t0 = profile_ticks();
  std::uint32_t n = loops;
  asm volatile(
      "1:\n\t"
      "subs %0, %0, #1\n\t"
      "bne 1b\n\t"
      "mov %0, #0"
      : "+r"(n)
      :
      : "cc");
  const std::uint64_t t1 = profile_ticks();
  return ticks_to_instructions(t1 - t0);
}

void profile_step_reset() noexcept {
  for (std::uint32_t i = 0U; i < kProfileParts; ++i) {
    g_spent[i] = 0U;
    g_depth[i] = 0U;
    g_open[i] = 0U;
  }
}

void profile_step_counts(std::uint64_t (&instructions)[kProfileParts]) noexcept {
  for (std::uint32_t i = 0U; i < kProfileParts; ++i) {
    instructions[i] = ticks_to_instructions(g_spent[i]);
  }
}

}  // namespace target
}  // namespace ecodrive
