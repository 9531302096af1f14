// Bounded, batched draining of a receive queue.
#include "ecodrive_hal_linux/rx_drain.hpp"

namespace ecodrive::hal {

DrainResult drain_batches(const BatchSource& src, const FrameSink& sink, CanFrame* buf, std::size_t capacity,
                          std::size_t max_batches) {
  DrainResult d{};
  if (src.read == nullptr || sink.on_frame == nullptr || buf == nullptr || capacity == 0U || max_batches == 0U) {
    d.status = PortStatus::kIoError;
    return d;
  }
  for (std::size_t b = 0; b < max_batches; ++b) {
    const BatchRead r = src.read(src.self, buf, capacity);
    ++d.reads;
    if (r.status != PortStatus::kOk) {
      d.status = r.status;
      return d;
    }
    ++d.batches;
    d.messages += r.messages;
    const std::size_t n = (r.frames < capacity) ? r.frames : capacity;
    for (std::size_t i = 0; i < n; ++i) { sink.on_frame(sink.self, buf[i]); }
    d.frames += n;
    if (r.messages < capacity) {
      d.status = PortStatus::kEmpty;  // a short batch: the queue was empty when it was read
      return d;
    }
  }
  d.limited = true;
  d.status = PortStatus::kOk;  // bound reached: frames may be left for the next cycle
  return d;
}

}  // namespace ecodrive::hal
