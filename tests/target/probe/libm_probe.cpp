// Diagnostic image (not part of the ECU): evaluates newlib's exp, log and log1p on a grid and
// writes [x, exp(x), log(p), log1p(-p)] records, which tools/target/libm_compare.py checks
// against the host's libm (glibc, through Python's math module) bit for bit.
#include <cmath>
#include <cstdint>

#include "ecodrive_target/image.hpp"
#include "ecodrive_target/semihosting.hpp"

int ecodrive::target::image_main() noexcept {
  constexpr std::uint32_t kSamples = 20000U;
  char cmdline[256] = {};
  if (!sh_get_cmdline(cmdline, sizeof(cmdline))) { return 2; }
  const char* path = cmdline;
  for (std::uint32_t i = 0U; (i < 255U) && (cmdline[i] != '\0'); ++i) {
    if (cmdline[i] == ' ') { path = &cmdline[i + 1U]; }
  }
  const ShHandle h = sh_open(path, ShMode::kWriteBinary);
  if (h < 0) { return 3; }
  for (std::uint32_t i = 0U; i < kSamples; ++i) {
    const double u = (static_cast<double>(i) + 0.5) / static_cast<double>(kSamples);  // (0, 1)
    const double x = -60.0 + (120.0 * u);
    const double rec[4] = {x, std::exp(x), std::log(u), std::log1p(-u)};
    if (!sh_write(h, rec, sizeof(rec))) { return 6; }
  }
  sh_close(h);
  return 0;
}
