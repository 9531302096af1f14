// Host implementation of the firmware fatal-error seam: print and abort.
#include "ecodrive/fatal.hpp"

#include <cstdio>
#include <cstdlib>

namespace ecodrive {

[[noreturn]] void fatal_error(const char* what, const char* file, int line) noexcept {
  // Decimal text of the line number without printf (no varargs).
  char digits[12] = {};
  int pos = 10;
  unsigned value = (line < 0) ? 0U : static_cast<unsigned>(line);
  do {
    digits[pos] = static_cast<char>('0' + static_cast<int>(value % 10U));
    --pos;
    value /= 10U;
  } while (value != 0U && pos >= 0);
  // The process aborts next: a failed write changes nothing, so the results are ignored.
  static_cast<void>(std::fputs("ecodrive fatal error: ", stderr));
  static_cast<void>(std::fputs(what, stderr));
  static_cast<void>(std::fputs(" (", stderr));
  static_cast<void>(std::fputs(file, stderr));
  static_cast<void>(std::fputs(":", stderr));
  static_cast<void>(std::fputs(&digits[pos + 1], stderr));
  static_cast<void>(std::fputs(")\n", stderr));
  std::abort();
}

}  // namespace ecodrive
