#pragma once
// The ECU image on qemu mps2-an500: exit codes, step budget and stack measurement. The budget
// constants are written here ONCE; the image prints them and tools/target/ reads them back.

#include <cstdint>

#include "ecodrive/step_budget.hpp"

namespace ecodrive::target {

/// Exit status of the ECU image (the emulator's exit code).
enum class ImageExit : int {
  kOk = 0,               ///< all steps ran, every step within the hard instruction ceiling
  kBadArguments = 2,     ///< semihosting command line is not "<image> <in> <out> <profile>"
  kOpenFailed = 3,       ///< a trace file could not be opened
  kBadHeader = 4,        ///< input trace header: wrong magic, version, kind or field count
  kTruncatedRecord = 5,  ///< input trace ends inside a record
  kWriteFailed = 6,      ///< output or profile trace could not be written
  kInitFailed = 7,       ///< the controller refused its parameters
  kOverBudget = 8,       ///< a step exceeded kStepInstructionCeiling
  kFatal = 9,            ///< fatal_error() was called (broken invariant)
  kFault = 10,           ///< a processor fault or unexpected interrupt
  kTooManySteps = 11,    ///< the input trace is longer than kMaxSteps (CAN log: kReplayMaxSteps)
  kBadLog = 12,          ///< the CAN log: a line that does not parse, or time running backwards
};

// The step budget (ecodrive::kStepInstructionCeiling, kStepInstructionAim) is written once, in
// firmware/include/ecodrive/step_budget.hpp, where it also sets the QP iteration caps; code in
// ecodrive::target names it unqualified.
/// Longest input trace the image accepts (one hour at 10 Hz).
inline constexpr std::uint32_t kMaxSteps = 36000U;

/// The image's program, called by Reset_Handler after start-up; returns the exit status.
int image_main() noexcept;

/// Deepest stack use since reset, from the painted stack (bytes).
std::uint32_t stack_high_water_bytes() noexcept;
/// Size of the stack the linker script reserves (bytes).
std::uint32_t stack_reserved_bytes() noexcept;

}  // namespace ecodrive::target
