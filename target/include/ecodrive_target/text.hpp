#pragma once
// Minimal number formatting for the ECU console (newlib's printf would pull in malloc).

#include <cstddef>
#include <cstdint>

namespace ecodrive::target {

/// Buffer size that holds any std::uint64_t in decimal plus the terminating NUL.
inline constexpr std::size_t kU64Digits = 21U;

/// Decimal text of v in buf (NUL-terminated); returns buf.
inline const char* format_u64(char (&buf)[kU64Digits], std::uint64_t v) noexcept {
  char rev[kU64Digits] = {};
  std::size_t n = 0U;
  do {
    rev[n] = static_cast<char>('0' + static_cast<int>(v % 10U));
    v /= 10U;
    ++n;
  } while ((v != 0U) && (n < (kU64Digits - 1U)));
  for (std::size_t i = 0U; i < n; ++i) { buf[i] = rev[n - 1U - i]; }
  buf[n] = '\0';
  return buf;
}

}  // namespace ecodrive::target
