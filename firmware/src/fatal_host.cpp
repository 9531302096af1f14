// Host implementation of the firmware fatal-error seam: print and abort.
#include "ecodrive/fatal.hpp"

#include <cstdio>
#include <cstdlib>

namespace ecodrive {

[[noreturn]] void fatal_error(const char* what, const char* file, int line) noexcept {
  std::fprintf(stderr, "ecodrive fatal error: %s (%s:%d)\n", what, file, line);
  std::abort();
}

}  // namespace ecodrive
