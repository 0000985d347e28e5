#include "pickcell/core/cycle/bounded_queue.hpp"

#include <gtest/gtest.h>

#include <thread>

#include "pickcell/core/cycle/queueing_observer.hpp"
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

TEST(QueueingObserver, ASlowConsumerLosesSamplesNotTheCell) {
  const Recipe recipe = test::recipe("belly-rolling");
  sim::SimRig rig(recipe, 1);
  QueueingObserver observer(4, 64, 8);  // a consumer that never reads
  const TrialRecord record = rig.cycle.run_trial(recipe, 0, &observer);
  EXPECT_EQ(record.end, TrialEnd::kCompleted);
  EXPECT_EQ(observer.vacuum().size(), 4u);
  EXPECT_GT(observer.vacuum().dropped(), 0u);
  EXPECT_EQ(observer.phases().size(), 9u);
  EXPECT_EQ(observer.trials().size(), 1u);
  // The trial's own record still holds every sample.
  std::size_t queued = 0;
  for (const auto& batch : observer.vacuum().drain()) queued += batch.samples.size();
  EXPECT_LT(queued, record.vacuum.size());
}

}  // namespace
}  // namespace pickcell
