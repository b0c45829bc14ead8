// Names and the bounded ingest queue, single-threaded (the concurrent case is stress/cep_stress.cpp).

#include <gtest/gtest.h>

#include <stdexcept>
#include <vector>

#include "swarmgrid/cep/event_queue.hpp"
#include "swarmgrid/cep/names.hpp"

namespace swarmgrid::cep {
namespace {

TEST(NameTable, InterningGivesDenseStableIds) {
  NameTable names;
  EXPECT_EQ(names.intern("uav-0"), 0u);
  EXPECT_EQ(names.intern("bird-3"), 1u);
  EXPECT_EQ(names.intern("uav-0"), 0u);  // the same name, the same id
  EXPECT_EQ(names.size(), 2u);
  EXPECT_EQ(names.find("bird-3"), NameId{1});
  EXPECT_FALSE(names.find("nobody").has_value());
  EXPECT_EQ(names.name_of(1), "bird-3");
  EXPECT_THROW((void)names.name_of(2), std::out_of_range);
}

TEST(EventQueue, AFullQueueRefusesAndCountsAndFreesRoomWhenDrained) {
  EventQueue q(3);
  auto p = q.make_producer();
  for (int i = 0; i < 3; ++i) EXPECT_TRUE(p.push(Event{StreamType::DroneLocEvent, 0, static_cast<NameId>(i)}));
  EXPECT_FALSE(p.push(Event{}));
  std::vector<Event> out;
  EXPECT_EQ(q.drain(out), 3u);
  EXPECT_TRUE(p.push(Event{}));
  const auto c = q.counters();
  EXPECT_EQ(c.pushed, 4u);
  EXPECT_EQ(c.dropped_full, 1u);
  EXPECT_EQ(c.drained, 3u);
}

TEST(EventQueue, BulkPushAdmitsWhatFitsInOrder) {
  EventQueue q(5);
  auto p = q.make_producer();
  std::vector<Event> batch(8);
  for (std::size_t i = 0; i < batch.size(); ++i) batch[i].name = static_cast<NameId>(i);
  EXPECT_EQ(p.push_bulk(batch.data(), batch.size()), 5u);
  std::vector<Event> out;
  ASSERT_EQ(q.drain(out), 5u);
  for (std::size_t i = 0; i < out.size(); ++i) EXPECT_EQ(out[i].name, i);  // FIFO for one producer
  EXPECT_EQ(q.counters().dropped_full, 3u);
}

TEST(EventQueue, EachProducerIsFifo) {
  EventQueue q(100);
  auto a = q.make_producer();
  auto b = q.make_producer();
  for (NameId i = 0; i < 10; ++i) {
    ASSERT_TRUE(a.push(Event{StreamType::DroneLocEvent, 0, i}));
    ASSERT_TRUE(b.push(Event{StreamType::MObsEvent, 0, 100 + i}));
  }
  std::vector<Event> out;
  ASSERT_EQ(q.drain(out), 20u);
  NameId next_a = 0, next_b = 100;
  for (const Event& e : out) {
    if (e.type == StreamType::DroneLocEvent) EXPECT_EQ(e.name, next_a++);
    else EXPECT_EQ(e.name, next_b++);
  }
}

}  // namespace
}  // namespace swarmgrid::cep
