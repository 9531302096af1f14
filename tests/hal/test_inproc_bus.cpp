// In-process bus: broadcast to the other ports, send order, filters, bounded queues with drop
// counting, virtual-clock timestamps, forced bus-off, CanPort wrapper.
#include <gtest/gtest.h>

#include "ecodrive_hal_linux/inproc_bus.hpp"

namespace ecodrive::hal {
namespace {

CanFrame frame(std::uint32_t id, std::uint8_t b0) {
  CanFrame f{};
  f.id = id;
  f.dlc = 2;
  f.data[0] = b0;
  f.data[1] = 0xEE;
  return f;
}

TEST(InProcBus, BroadcastsToOtherPortsInSendOrderWithBusTime) {
  InProcBus bus;
  const int a = bus.attach(nullptr, 0, 16);
  const int b = bus.attach(nullptr, 0, 16);
  const int c = bus.attach(nullptr, 0, 16);
  ASSERT_GE(a, 0);
  bus.set_time_us(1000);
  ASSERT_EQ(bus.send(a, frame(0x100, 1)), PortStatus::kOk);
  bus.set_time_us(2000);
  ASSERT_EQ(bus.send(c, frame(0x200, 2)), PortStatus::kOk);
  CanFrame f{};
  EXPECT_EQ(bus.pending(a), 1U);  // only c's frame: a does not hear itself
  ASSERT_EQ(bus.receive(b, f), PortStatus::kOk);
  EXPECT_EQ(f.id, 0x100U);
  EXPECT_EQ(f.timestamp_us, 1000U);
  ASSERT_EQ(bus.receive(b, f), PortStatus::kOk);
  EXPECT_EQ(f.id, 0x200U);
  EXPECT_EQ(f.timestamp_us, 2000U);
  EXPECT_EQ(bus.receive(b, f), PortStatus::kEmpty);
  ASSERT_EQ(bus.receive(a, f), PortStatus::kOk);
  EXPECT_EQ(f.id, 0x200U);
  ASSERT_EQ(bus.receive(c, f), PortStatus::kOk);
  EXPECT_EQ(f.id, 0x100U);
  EXPECT_EQ(bus.stats(a).sent, 1U);
  EXPECT_EQ(bus.stats(b).received, 2U);
}

TEST(InProcBus, FiltersSelectIds) {
  InProcBus bus;
  const int tx = bus.attach(nullptr, 0, 4);
  const InProcFilter objects{0x110, 0x7F8};  // 0x110..0x117
  const int rx = bus.attach(&objects, 1, 16);
  for (std::uint32_t id = 0x10E; id <= 0x119; ++id) {
    ASSERT_EQ(bus.send(tx, frame(id, 0)), PortStatus::kOk);
  }
  EXPECT_EQ(bus.pending(rx), 8U);
  EXPECT_EQ(bus.stats(rx).filtered, 4U);
  CanFrame f{};
  ASSERT_EQ(bus.receive(rx, f), PortStatus::kOk);
  EXPECT_EQ(f.id, 0x110U);
}

TEST(InProcBus, FullQueueDropsNewestAndCounts) {
  InProcBus bus;
  const int tx = bus.attach(nullptr, 0, 4);
  const int slow = bus.attach(nullptr, 0, 3);
  const int fast = bus.attach(nullptr, 0, 16);
  for (std::uint8_t k = 0; k < 5; ++k) {
    ASSERT_EQ(bus.send(tx, frame(0x100, k)), PortStatus::kOk);  // the sender never blocks
  }
  EXPECT_EQ(bus.stats(slow).dropped, 2U);
  EXPECT_EQ(bus.stats(fast).dropped, 0U);
  CanFrame f{};
  for (std::uint8_t k = 0; k < 3; ++k) {
    ASSERT_EQ(bus.receive(slow, f), PortStatus::kOk);
    EXPECT_EQ(f.data[0], k);  // the oldest frames are kept, in order
  }
  EXPECT_EQ(bus.receive(slow, f), PortStatus::kEmpty);
  // Ring buffer keeps working after wrap-around.
  for (std::uint8_t k = 10; k < 13; ++k) bus.send(tx, frame(0x100, k));
  for (std::uint8_t k = 10; k < 13; ++k) {
    ASSERT_EQ(bus.receive(slow, f), PortStatus::kOk);
    EXPECT_EQ(f.data[0], k);
  }
}

TEST(InProcBus, BusOffInvalidFramesAndBadPorts) {
  InProcBus bus;
  const int a = bus.attach(nullptr, 0, 4);
  const int b = bus.attach(nullptr, 0, 4);
  bus.set_bus_off(a, true);
  EXPECT_EQ(bus.send(a, frame(0x100, 0)), PortStatus::kBusOff);
  EXPECT_EQ(bus.stats(a).tx_bus_off, 1U);
  EXPECT_EQ(bus.pending(b), 0U);
  bus.set_bus_off(a, false);
  EXPECT_EQ(bus.send(a, frame(0x100, 0)), PortStatus::kOk);
  CanFrame bad = frame(0x800, 0);  // 12-bit id on an 11-bit frame
  EXPECT_EQ(bus.send(a, bad), PortStatus::kInvalidFrame);
  bad = frame(0x100, 0);
  bad.dlc = 9;
  EXPECT_EQ(bus.send(a, bad), PortStatus::kInvalidFrame);
  EXPECT_EQ(bus.send(7, frame(0x100, 0)), PortStatus::kClosed);
  CanFrame f{};
  EXPECT_EQ(bus.receive(-1, f), PortStatus::kClosed);
  EXPECT_EQ(bus.attach(nullptr, 0, 0), -1);
  EXPECT_EQ(bus.attach(nullptr, 0, kInProcMaxQueue + 1), -1);
  for (std::size_t k = bus.num_ports(); k < kInProcMaxPorts; ++k) {
    EXPECT_GE(bus.attach(nullptr, 0, 1), 0);
  }
  EXPECT_EQ(bus.attach(nullptr, 0, 1), -1);
}

TEST(InProcBus, CanPortWrapperAndDeterminism) {
  // Two identical runs give identical frame sequences.
  std::uint64_t sums[2] = {0, 0};
  for (int run = 0; run < 2; ++run) {
    InProcBus bus;
    const int ia = bus.attach(nullptr, 0, 8);
    const int ib = bus.attach(nullptr, 0, 8);
    const CanPort a = bus.port(ia);
    const CanPort b = bus.port(ib);
    for (std::uint8_t k = 0; k < 20; ++k) {
      bus.set_time_us(100U * k);
      ASSERT_EQ(port_send(a, frame(0x100U + k, k)), PortStatus::kOk);
      CanFrame f{};
      ASSERT_EQ(port_receive(b, f), PortStatus::kOk);
      sums[run] = sums[run] * 31U + f.id + f.timestamp_us + f.data[0];
    }
    CanFrame f{};
    EXPECT_EQ(port_receive(b, f), PortStatus::kEmpty);
  }
  EXPECT_EQ(sums[0], sums[1]);
  const CanPort none{};
  CanFrame f{};
  EXPECT_EQ(port_send(none, f), PortStatus::kClosed);
}

}  // namespace
}  // namespace ecodrive::hal
