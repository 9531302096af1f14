// NEGATIVE CHECK (must fail the no-heap proof): a firmware-like TU that uses std::vector.
#include <cstddef>
#include <vector>

#include "ecodrive_target/image.hpp"

int ecodrive::target::image_main() noexcept {
  std::vector<double> v;
  for (std::size_t i = 0U; i < 16U; ++i) { v.push_back(static_cast<double>(i)); }
  return static_cast<int>(v.size()) - 16;
}
