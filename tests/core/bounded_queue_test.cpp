#include "pickcell/core/cycle/bounded_queue.hpp"

#include <gtest/gtest.h>

#include <thread>

#include "sim_runs.hpp"

namespace pickcell {
namespace {

TEST(BoundedQueue, DropsTheOldestWhenFullAndCountsIt) {
  BoundedQueue<int> q(3);
  for (int i = 0; i < 5; ++i) q.push(i);
  EXPECT_EQ(q.size(), 3u);
  EXPECT_EQ(q.dropped(), 2u);
  EXPECT_EQ(q.pop().value(), 2);
  EXPECT_EQ(q.drain(), (std::vector<int>{3, 4}));
  EXPECT_FALSE(q.pop().has_value());
}

TEST(BoundedQueue, ProducersNeverBlockOnAConsumerThatStopped) {
  BoundedQueue<int> q(100);
  std::thread producer([&] {
    for (int i = 0; i < 100000; ++i) q.push(i);
  });
  producer.join();  // finishes although nobody consumes
  EXPECT_EQ(q.size(), 100u);
  EXPECT_EQ(q.dropped(), 100000u - 100u);
  EXPECT_EQ(q.drain().back(), 99999);
}

TEST(LiveTap, ASlowConsumerLosesSamplesNotTheCell) {
  const Recipe recipe = test::recipe("belly-rolling");
  sim::SimRig rig(recipe, 1);
  BoundedQueue<VacuumSample> tap(100);  // a consumer that never reads
  rig.cell.ports().vacuum.set_live_tap(&tap);
  const TrialRecord record = rig.cycle.run_trial(recipe, 0);
  EXPECT_EQ(record.end, TrialEnd::kCompleted);
  EXPECT_EQ(tap.size(), 100u);
  EXPECT_EQ(tap.dropped() + tap.size(), record.vacuum.size());
  // The newest samples are what the tap keeps; the record still has them all.
  EXPECT_DOUBLE_EQ(tap.drain().back().t_s, record.vacuum.back().t_s);
}

}  // namespace
}  // namespace pickcell
