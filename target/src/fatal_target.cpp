// Target implementation of the firmware fatal-error seam (fatal.hpp): print the broken
// invariant on the semihosting console and stop the emulator with ImageExit::kFatal.
#include "ecodrive/fatal.hpp"

#include "ecodrive_target/image.hpp"
#include "ecodrive_target/semihosting.hpp"
#include "ecodrive_target/text.hpp"

namespace ecodrive {

[[noreturn]] void fatal_error(const char* what, const char* file, int line) noexcept {
  target::sh_write0("ecodrive fatal error: ");
  target::sh_write0((what != nullptr) ? what : "?");
  target::sh_write0(" (");
  target::sh_write0((file != nullptr) ? file : "?");
  target::sh_write0(":");
  char digits[target::kU64Digits] = {};
  target::sh_write0(target::format_u64(digits, (line > 0) ? static_cast<std::uint64_t>(line) : 0U));
  target::sh_write0(")\n");
  target::sh_exit(static_cast<int>(target::ImageExit::kFatal));
}

}  // namespace ecodrive
