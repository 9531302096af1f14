#pragma once
// Minimal text handling for the ECU console: number formatting (newlib's printf would pull in
// malloc) and the semihosting command line's words.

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

/// Split the first `bytes` characters of a command line in place into whitespace-separated words:
/// the first N go to args; returns how many words there are (more than N: the rest are not stored).
template <std::size_t N>
std::size_t split_args(char* line, std::size_t bytes, const char* (&args)[N]) noexcept {
  std::size_t n = 0U;
  bool in_word = false;
  for (std::size_t i = 0U; (i < bytes) && (line[i] != '\0'); ++i) {
    const bool space = (line[i] == ' ') || (line[i] == '\t');
    if (space) {
      line[i] = '\0';
      in_word = false;
    } else if (!in_word) {
      in_word = true;
      if (n < N) { args[n] = &line[i]; }
      ++n;
    } else {
      // inside a word
    }
  }
  return n;
}

}  // namespace ecodrive::target
