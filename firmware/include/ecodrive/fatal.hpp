#pragma once
// Fatal-error seam of the firmware: the only way firmware code stops. The host provides an
// implementation that prints and aborts (firmware/src/fatal_host.cpp); the ECU image provides
// its own (target/). It is reached only on a broken invariant, never on bad input data.

namespace ecodrive {

/// Report a broken invariant (expression text, file, line) and stop; never returns.
[[noreturn]] void fatal_error(const char* what, const char* file, int line) noexcept;

}  // namespace ecodrive
