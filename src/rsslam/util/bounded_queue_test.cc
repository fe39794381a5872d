#include "rsslam/util/bounded_queue.h"

#include <gtest/gtest.h>

#include <thread>
#include <vector>

namespace rsslam {
namespace {

TEST(BoundedQueue, DeliversEverythingInOrderAcrossThreadsThenEnds) {
  BoundedQueue<int> q(3);
  std::vector<int> got;
  std::thread consumer([&] {
    while (auto v = q.Pop()) got.push_back(*v);
  });
  for (int i = 0; i < 1000; ++i) ASSERT_TRUE(q.Push(i));
  q.Close();
  consumer.join();
  ASSERT_EQ(got.size(), 1000u);
  for (int i = 0; i < 1000; ++i) EXPECT_EQ(got[i], i);
}

TEST(BoundedQueue, TryPushFailsWhenFullAndPushFailsAfterClose) {
  BoundedQueue<int> q(2);
  EXPECT_TRUE(q.TryPush(1));
  EXPECT_TRUE(q.TryPush(2));
  EXPECT_FALSE(q.TryPush(3));
  q.Close();
  EXPECT_FALSE(q.Push(4));
  EXPECT_EQ(*q.Pop(), 1);  // queued items are still drained after close
  EXPECT_EQ(*q.Pop(), 2);
  EXPECT_FALSE(q.Pop().has_value());
}

TEST(BoundedQueue, CloseWakesABlockedProducer) {
  BoundedQueue<int> q(1);
  ASSERT_TRUE(q.Push(1));
  bool pushed = true;
  std::thread producer([&] { pushed = q.Push(2); });
  q.Close();
  producer.join();
  EXPECT_FALSE(pushed);
}

TEST(BoundedQueue, PushEvictingReplacesTheOldestEvictableItem) {
  BoundedQueue<int> q(3);
  int evicted = 0;
  const auto odd = [](int v) { return v % 2 != 0; };
  for (int v : {2, 1, 3}) ASSERT_TRUE(q.PushEvicting(v, odd, &evicted));
  EXPECT_EQ(evicted, 0);
  ASSERT_TRUE(q.PushEvicting(4, odd, &evicted));  // full: 1 (the oldest odd one) goes
  EXPECT_EQ(evicted, 1);
  EXPECT_EQ(q.size(), 3u);
  EXPECT_EQ(*q.Pop(), 2);
  EXPECT_EQ(*q.Pop(), 3);
  EXPECT_EQ(*q.Pop(), 4);
}

TEST(BoundedQueue, PushEvictingWaitsWhenNothingMayBeEvicted) {
  BoundedQueue<int> q(1);
  int evicted = 0;
  const auto none = [](int) { return false; };
  ASSERT_TRUE(q.PushEvicting(1, none, &evicted));
  std::thread consumer([&] { EXPECT_EQ(*q.Pop(), 1); });
  ASSERT_TRUE(q.PushEvicting(2, none, &evicted));  // returns once the consumer took 1
  consumer.join();
  EXPECT_EQ(evicted, 0);
  EXPECT_EQ(*q.Pop(), 2);
}

}  // namespace
}  // namespace rsslam
