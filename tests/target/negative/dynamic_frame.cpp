// NEGATIVE CHECK (must fail the stack analysis): a frame whose size depends on run-time data.
#include <cstddef>

extern "C" double neg_dynamic_frame_entry(std::size_t n, const double* x) {
  auto* tmp = static_cast<double*>(__builtin_alloca(n * sizeof(double)));
  double s = 0.0;
  for (std::size_t i = 0U; i < n; ++i) {
    tmp[i] = 2.0 * x[i];
    s += tmp[i];
  }
  return s;
}
