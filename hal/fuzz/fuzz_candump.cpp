// libFuzzer target: the candump line parser. A parsed line must format back to a line that parses
// to the same frame (round trip), and the formatter must never overflow its buffer.
#include <cstdint>
#include <cstdlib>
#include <cstring>

#include "ecodrive_hal/candump.hpp"

using namespace ecodrive::hal;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  CanFrame f{};
  char ifn[kCandumpIfnameSize] = {};
  if (candump_parse(reinterpret_cast<const char*>(data), size, f, ifn) != CandumpStatus::kOk) {
    return 0;
  }
  char line[kCandumpMaxLine];
  std::size_t len = 0;
  if (candump_format(f, ifn, line, sizeof(line), len) != CandumpStatus::kOk) std::abort();
  if (len >= sizeof(line) || line[len] != '\0') std::abort();
  CanFrame g{};
  char ifn2[kCandumpIfnameSize] = {};
  if (candump_parse(line, len, g, ifn2) != CandumpStatus::kOk) std::abort();
  if (g.id != f.id || g.dlc != f.dlc || g.flags != f.flags || g.timestamp_us != f.timestamp_us ||
      std::memcmp(g.data, f.data, kCanMaxDlc) != 0 || std::strcmp(ifn, ifn2) != 0) {
    std::abort();
  }
  return 0;
}
