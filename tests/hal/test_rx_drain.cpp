// The batched, bounded receive drain (rx_drain.hpp) against a fake batch source, and the receive
// filters generated from the DBC's receiver lists (no kernel needed; the recvmmsg path itself runs
// in the vcan VM: hal/apps/can_selftest.cpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <iterator>
#include <vector>

#include "ecodrive_hal/messages.hpp"
#include "ecodrive_hal_linux/rx_drain.hpp"
#include "ecodrive_hal_linux/socketcan.hpp"

namespace ecodrive::hal {
namespace {

// A queue of numbered frames read in batches; `fail_at_read` makes that read return an error,
// `error_every` makes every n-th message a consumed error frame (taken, not delivered).
struct FakeQueue {
  std::size_t queued = 0;
  std::size_t next = 0;
  std::size_t reads = 0;
  std::size_t fail_at_read = 0;  // 1-based; 0 = never
  std::size_t error_every = 0;
};

BatchRead fake_read(void* self, CanFrame* out, std::size_t capacity) {
  auto& q = *static_cast<FakeQueue*>(self);
  ++q.reads;
  BatchRead r{};
  if (q.fail_at_read == q.reads) {
    r.status = PortStatus::kIoError;
    return r;
  }
  if (q.next == q.queued) { return r; }  // kEmpty
  r.status = PortStatus::kOk;
  while (r.messages < capacity && q.next < q.queued) {
    const std::size_t k = q.next++;
    ++r.messages;
    if (q.error_every != 0U && (k + 1U) % q.error_every == 0U) { continue; }
    CanFrame f{};
    f.id = 0x100;
    f.dlc = 8;
    f.timestamp_us = 1000U + k;
    f.data[1] = static_cast<std::uint8_t>(k & 0xFFU);
    f.data[2] = static_cast<std::uint8_t>(k >> 8U);
    out[r.frames++] = f;
  }
  return r;
}

struct Collected {
  std::vector<std::size_t> seq;
};

void collect(void* self, const CanFrame& f) {
  static_cast<Collected*>(self)->seq.push_back(static_cast<std::size_t>(f.data[1] | (f.data[2] << 8U)));
}

bool in_order(const std::vector<std::size_t>& v, std::size_t first) {
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (v[i] != first + i) { return false; }
  }
  return true;
}

TEST(RxDrain, ABacklogIsDrainedInOrderInFullBatchesAndOneShortOne) {
  FakeQueue q{};
  q.queued = 500;
  Collected c;
  CanFrame buf[32];
  const DrainResult d = drain_batches(BatchSource{&q, &fake_read}, FrameSink{&c, &collect}, buf, 32, 64);
  EXPECT_EQ(d.status, PortStatus::kEmpty);
  EXPECT_FALSE(d.limited);
  EXPECT_EQ(d.frames, 500U);
  EXPECT_EQ(d.messages, 500U);
  EXPECT_EQ(d.batches, (500U + 31U) / 32U);  // 15 full batches and one of 20
  EXPECT_EQ(d.reads, d.batches);             // the short batch ends it: no extra read
  ASSERT_EQ(c.seq.size(), 500U);
  EXPECT_TRUE(in_order(c.seq, 0));
}

TEST(RxDrain, AFullLastBatchCostsOneEmptyRead) {
  FakeQueue q{};
  q.queued = 64;
  Collected c;
  CanFrame buf[32];
  const DrainResult d = drain_batches(BatchSource{&q, &fake_read}, FrameSink{&c, &collect}, buf, 32, 8);
  EXPECT_EQ(d.status, PortStatus::kEmpty);
  EXPECT_EQ(d.frames, 64U);
  EXPECT_EQ(d.batches, 2U);
  EXPECT_EQ(d.reads, 3U);
}

TEST(RxDrain, TheBatchBoundStopsTheDrainAndTheRestComesNextCycle) {
  FakeQueue q{};
  q.queued = 500;
  Collected c;
  CanFrame buf[32];
  const BatchSource src{&q, &fake_read};
  const FrameSink sink{&c, &collect};
  const DrainResult d1 = drain_batches(src, sink, buf, 32, 4);
  EXPECT_TRUE(d1.limited);
  EXPECT_EQ(d1.status, PortStatus::kOk);
  EXPECT_EQ(d1.frames, 4U * 32U);
  EXPECT_EQ(d1.reads, 4U);
  EXPECT_EQ(q.next, 128U);  // nothing read beyond the bound
  const DrainResult d2 = drain_batches(src, sink, buf, 32, 64);
  EXPECT_FALSE(d2.limited);
  EXPECT_EQ(d1.frames + d2.frames, 500U);
  ASSERT_EQ(c.seq.size(), 500U);
  EXPECT_TRUE(in_order(c.seq, 0));  // nothing lost or reordered across the two cycles
}

TEST(RxDrain, ConsumedErrorFramesCountAsMessagesNotFrames) {
  FakeQueue q{};
  q.queued = 40;
  q.error_every = 4;  // 10 of the 40 messages are consumed error frames
  Collected c;
  CanFrame buf[32];
  const DrainResult d = drain_batches(BatchSource{&q, &fake_read}, FrameSink{&c, &collect}, buf, 32, 8);
  EXPECT_EQ(d.messages, 40U);
  EXPECT_EQ(d.frames, 30U);
  EXPECT_EQ(d.batches, 2U);  // a full batch of 32 messages (24 frames), then 8 messages
  EXPECT_EQ(d.status, PortStatus::kEmpty);
}

TEST(RxDrain, AReadErrorStopsTheDrainWithItsStatus) {
  FakeQueue q{};
  q.queued = 100;
  q.fail_at_read = 2;
  Collected c;
  CanFrame buf[32];
  const DrainResult d = drain_batches(BatchSource{&q, &fake_read}, FrameSink{&c, &collect}, buf, 32, 8);
  EXPECT_EQ(d.status, PortStatus::kIoError);
  EXPECT_EQ(d.frames, 32U);  // the first batch was delivered
  EXPECT_EQ(d.reads, 2U);
}

TEST(RxDrain, BadArgumentsAreANamedErrorAndReadNothing) {
  FakeQueue q{};
  q.queued = 10;
  Collected c;
  CanFrame buf[4];
  const BatchSource src{&q, &fake_read};
  const FrameSink sink{&c, &collect};
  EXPECT_EQ(drain_batches(src, sink, buf, 0, 8).status, PortStatus::kIoError);
  EXPECT_EQ(drain_batches(src, sink, buf, 4, 0).status, PortStatus::kIoError);
  EXPECT_EQ(drain_batches(src, sink, nullptr, 4, 8).status, PortStatus::kIoError);
  EXPECT_EQ(drain_batches(BatchSource{}, sink, buf, 4, 8).status, PortStatus::kIoError);
  EXPECT_EQ(drain_batches(src, FrameSink{}, buf, 4, 8).status, PortStatus::kIoError);
  EXPECT_EQ(q.reads, 0U);
  EXPECT_TRUE(c.seq.empty());
}

TEST(RxDrain, TheDefaultBoundExceedsWhatTheBusCarriesPerTick) {
  // The shortest classic frame (no data, no stuffing: 34 + 13 bits) at the DBC's bit rate, per 10 ms.
  const std::size_t per_tick = static_cast<std::size_t>(kBusBitrate) / 100U / 47U;
  EXPECT_GT(kSocketCanBatch * kSocketCanMaxBatches, per_tick);
}

bool passes(const SocketCanConfig& c, std::uint32_t id) {
  for (std::size_t i = 0; i < c.num_filters; ++i) {
    if ((id & c.filters[i].mask) == (c.filters[i].id & c.filters[i].mask) && !c.filters[i].extended) { return true; }
  }
  return false;
}

TEST(RxFilters, EachNodeReceivesExactlyTheMessagesTheDbcNamesItReceiverOf) {
  for (std::size_t n = 0; n < kNumNodes; ++n) {
    const auto bit = node_bit(static_cast<NodeId>(n));
    SocketCanConfig c{};
    const bool any = std::any_of(std::begin(kMessages), std::end(kMessages),
                                 [&](const MessageSpec& m) { return (m.receivers & bit) != 0U; });
    ASSERT_EQ(socketcan_filters_for(bit, c), any) << node_name(static_cast<NodeId>(n));
    if (!any) { continue; }
    for (const MessageSpec& m : kMessages) {
      EXPECT_EQ(passes(c, m.id), (m.receivers & bit) != 0U) << node_name(static_cast<NodeId>(n)) << " " << m.name;
    }
    EXPECT_FALSE(passes(c, 0x001U));  // the babbler's foreign id
  }
}

TEST(RxFilters, TheEcuHearsItsInputsAndNotItsOwnOutputs) {
  SocketCanConfig c{};
  ASSERT_TRUE(socketcan_filters_for(node_bit(NodeId::kEcu), c));
  EXPECT_TRUE(passes(c, kEgoStateId));
  EXPECT_TRUE(passes(c, kSilSyncId));
  for (const std::uint32_t id : kObjectIds) { EXPECT_TRUE(passes(c, id)); }
  EXPECT_FALSE(passes(c, kControllerOutputId));
  EXPECT_FALSE(passes(c, kHeartbeatId));
  EXPECT_FALSE(passes(c, kEcuDiagId));
  SocketCanConfig v{};
  ASSERT_TRUE(socketcan_filters_for(node_bit(NodeId::kVehicle), v));
  EXPECT_TRUE(passes(v, kControllerOutputId));
  EXPECT_FALSE(passes(v, kEgoStateId));
}

TEST(RxFilters, AnEmptyNodeSetIsRefusedNotAnOpenSocket) {
  SocketCanConfig c{};
  c.num_filters = 1;
  EXPECT_FALSE(socketcan_filters_for(0U, c));
  EXPECT_EQ(c.num_filters, 1U);  // untouched
}

}  // namespace
}  // namespace ecodrive::hal
