#pragma once
// Bounded, batched draining of a receive queue: the loop behind SocketCan::drain (one recvmmsg per
// batch, until the queue is empty or a bound is reached), as a seam testable without a kernel.

#include <cstddef>

#include "ecodrive_hal/can_frame.hpp"
#include "ecodrive_hal/can_port.hpp"

namespace ecodrive::hal {

/// What one batched read returned.
struct BatchRead {
  PortStatus status = PortStatus::kEmpty;  ///< kOk: messages > 0 taken; kEmpty: queue empty; else the error
  std::size_t messages = 0;                ///< messages taken from the queue (data and consumed error frames)
  std::size_t frames = 0;                  ///< frames written to the output, in queue order (<= messages)
};

/// A queue read in batches: `read` takes up to `capacity` queued messages at once into `out`.
struct BatchSource {
  void* self = nullptr;                                                          ///< backend state
  BatchRead (*read)(void* self, CanFrame* out, std::size_t capacity) = nullptr;  ///< one batched read
};

/// Where drained frames go, one call per frame in queue order.
struct FrameSink {
  void* self = nullptr;                                       ///< consumer state
  void (*on_frame)(void* self, const CanFrame& f) = nullptr;  ///< take one frame
};

/// Outcome of one bounded drain (the figures the ECU reports per cycle).
struct DrainResult {
  std::size_t frames = 0;    ///< frames handed to the sink
  std::size_t messages = 0;  ///< messages taken from the queue
  std::size_t batches = 0;   ///< reads that returned messages
  std::size_t reads = 0;     ///< read calls made (system calls for SocketCan)
  bool limited = false;      ///< stopped at max_batches after a full batch: the queue may hold more
  /// kEmpty: drained; kOk: bound reached (limited); kIoError: bad arguments; else the read's status.
  PortStatus status = PortStatus::kEmpty;
};

/// Read batches of up to `capacity` messages into `buf` and hand every frame to `sink`, until a
/// read returns fewer than `capacity` messages (the queue was empty at that instant: no further
/// read), kEmpty, an error (returned in status), or `max_batches` full batches (limited = true).
/// At most max_batches reads; no source/sink/buffer or capacity/max_batches 0: status kIoError,
/// nothing read.
DrainResult drain_batches(const BatchSource& src, const FrameSink& sink, CanFrame* buf, std::size_t capacity,
                          std::size_t max_batches);

}  // namespace ecodrive::hal
