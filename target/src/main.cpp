// The ECU image: replay an input trace through the control step, write the commands and the
// per-step instruction counts back (semihosting files), report budget and stack, exit with a
// named status (image.hpp). Command line (qemu -semihosting-config arg=...):
//   <image> <input.trace> <output.trace> <profile.trace>

#include <cstddef>
#include <cstdint>

#include "ecodrive/profile.hpp"
#include "ecodrive_target/image.hpp"
#include "ecodrive_target/profile_target.hpp"
#include "ecodrive_target/semihosting.hpp"
#include "ecodrive_target/struct_sizes.hpp"
#include "ecodrive_target/text.hpp"
#include "ecodrive_target/trace_format.hpp"
#include "ecu_step.hpp"

namespace ecodrive::target {
namespace {

constexpr std::size_t kCmdlineBytes = 512U;
constexpr std::size_t kMaxArgs = 4U;
constexpr std::uint32_t kProfileFields = 1U + kProfileParts;  // step index + one count per part

void print_kv(const char* key, std::uint64_t value) noexcept {
  char digits[kU64Digits] = {};
  sh_write0("ecodrive-target: ");
  sh_write0(key);
  sh_write0("=");
  sh_write0(format_u64(digits, value));
  sh_write0("\n");
}

bool write_header(ShHandle h, TraceKind kind, std::uint32_t fields) noexcept {
  std::uint8_t bytes[kTraceHeaderBytes] = {};
  encode_trace_header(TraceHeader{kTraceVersion, kind, fields, 0U}, bytes);
  return sh_write(h, bytes, sizeof(bytes));
}

ImageExit run() noexcept {
  static char cmdline[kCmdlineBytes] = {};
  const char* args[kMaxArgs] = {nullptr, nullptr, nullptr, nullptr};
  if (!sh_get_cmdline(cmdline, sizeof(cmdline)) || (split_args(cmdline, sizeof(cmdline), args) != kMaxArgs)) {
    sh_write0("ecodrive-target: usage: <image> <input.trace> <output.trace> <profile.trace>\n");
    return ImageExit::kBadArguments;
  }
  const ShHandle in = sh_open(args[1], ShMode::kReadBinary);
  const ShHandle out = sh_open(args[2], ShMode::kWriteBinary);
  const ShHandle prof = sh_open(args[3], ShMode::kWriteBinary);
  if ((in < 0) || (out < 0) || (prof < 0)) {
    sh_write0("ecodrive-target: cannot open a trace file\n");
    return ImageExit::kOpenFailed;
  }
  std::uint8_t header_bytes[kTraceHeaderBytes] = {};
  TraceHeader header{};
  if ((sh_read(in, header_bytes, sizeof(header_bytes)) != sizeof(header_bytes)) ||
      (decode_trace_header(header_bytes, TraceKind::kInput, kInputFields, header) != TraceError::kNone)) {
    sh_write0("ecodrive-target: input trace header rejected (magic, version, kind or field count)\n");
    return ImageExit::kBadHeader;
  }
  if (!write_header(out, TraceKind::kOutput, kOutputFields) ||
      !write_header(prof, TraceKind::kProfile, kProfileFields)) {
    return ImageExit::kWriteFailed;
  }
  if (ecu_init(header.config) != ConfigError::kNone) {
    sh_write0("ecodrive-target: controller configuration of the input trace rejected\n");
    return ImageExit::kInitFailed;
  }

  print_struct_sizes();
  profile_init();
  constexpr std::uint32_t kCalibrationLoops = 100000U;
  print_kv("calibration_expected_instructions", (2U * kCalibrationLoops) + 1U);
  print_kv("calibration_measured_instructions", profile_calibrate(kCalibrationLoops));
  std::uint64_t worst_step = 0U;
  std::uint32_t steps = 0U;
  ImageExit status = ImageExit::kOk;
  for (std::uint32_t k = 0U; k <= kMaxSteps; ++k) {
    double input[kInputFields] = {};
    const std::size_t got = sh_read(in, input, sizeof(input));
    if (got == 0U) { break; }
    if (got != sizeof(input)) {
      status = ImageExit::kTruncatedRecord;
      break;
    }
    if (k == kMaxSteps) {
      status = ImageExit::kTooManySteps;
      break;
    }
    double output[kOutputFields] = {};
    profile_step_reset();
    ECODRIVE_PROFILE_BEGIN(kStep);
    ecu_step(input, output);
#if defined(ECODRIVE_NEGATIVE_BURN_INSTRUCTIONS)
    // Negative variant only (neg_over_budget, tools/target/run_negative_checks.sh): a step made
    // deliberately over budget by a bounded busy loop of 2 instructions per iteration.
    static_cast<void>(profile_calibrate(static_cast<std::uint32_t>(ECODRIVE_NEGATIVE_BURN_INSTRUCTIONS / 2U)));
#endif
    ECODRIVE_PROFILE_END(kStep);
    std::uint64_t counts[kProfileParts] = {};
    profile_step_counts(counts);
    std::uint64_t record[kProfileFields] = {};
    record[0] = k;
    for (std::uint32_t i = 0U; i < kProfileParts; ++i) { record[1U + i] = counts[i]; }
    if (!sh_write(out, output, sizeof(output)) || !sh_write(prof, record, sizeof(record))) {
      status = ImageExit::kWriteFailed;
      break;
    }
    const std::uint64_t step = counts[static_cast<std::uint32_t>(ProfilePart::kStep)];
    worst_step = (step > worst_step) ? step : worst_step;
    ++steps;
  }
  sh_close(in);
  sh_close(out);
  sh_close(prof);

  print_kv("steps", steps);
  print_kv("worst_step_instructions", worst_step);
  print_kv("budget_ceiling_instructions", kStepInstructionCeiling);
  print_kv("budget_aim_instructions", kStepInstructionAim);
  print_kv("stack_high_water_bytes", stack_high_water_bytes());
  print_kv("stack_reserved_bytes", stack_reserved_bytes());
  if ((status == ImageExit::kOk) && (worst_step > kStepInstructionCeiling)) {
    sh_write0("ecodrive-target: a step exceeded the instruction ceiling\n");
    status = ImageExit::kOverBudget;
  }
  print_kv("exit", static_cast<std::uint64_t>(status));
  return status;
}

}  // namespace

int image_main() noexcept { return static_cast<int>(run()); }

}  // namespace ecodrive::target
