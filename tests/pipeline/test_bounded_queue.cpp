// The bounded queue between the stages of `sylva run` (issue 7): order, blocking when full,
// close() ends the stream after draining, a closed queue refuses pushes.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>
#include <vector>

#include "sylva/pipeline/bounded_queue.hpp"

using sylva::pipeline::BoundedQueue;

TEST(BoundedQueue, FifoAndDrainAfterClose) {
  BoundedQueue<int> q(3);
  EXPECT_TRUE(q.push(1));
  EXPECT_TRUE(q.push(2));
  q.close();
  EXPECT_FALSE(q.push(3));
  EXPECT_EQ(q.pop(), 1);
  EXPECT_EQ(q.pop(), 2);
  EXPECT_EQ(q.pop(), std::nullopt);
}

TEST(BoundedQueue, ProducerBlocksWhileFull) {
  BoundedQueue<int> q(2);
  std::atomic<int> pushed{0};
  std::thread producer([&] {
    for (int i = 0; i < 5; ++i) {
      q.push(i);
      ++pushed;
    }
    q.close();
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(pushed.load(), 2);  // capacity 2: the third push waits for a pop
  EXPECT_EQ(q.size(), 2u);
  std::vector<int> got;
  while (auto v = q.pop()) got.push_back(*v);
  producer.join();
  EXPECT_EQ(got, (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_LE(q.high_water(), 2u);
}

TEST(BoundedQueue, CloseWakesBlockedProducerAndConsumer) {
  BoundedQueue<int> full(1), empty(1);
  full.push(0);
  bool push_result = true;
  std::optional<int> pop_result = 7;
  std::thread producer([&] { push_result = full.push(1); });
  std::thread consumer([&] { pop_result = empty.pop(); });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  full.close();
  empty.close();
  producer.join();
  consumer.join();
  EXPECT_FALSE(push_result);
  EXPECT_EQ(pop_result, std::nullopt);
}

TEST(BoundedQueue, ManyItemsTwoStages) {
  BoundedQueue<int> a(2), b(2);
  std::thread s1([&] {
    for (int i = 0; i < 1000; ++i) a.push(i);
    a.close();
  });
  std::thread s2([&] {
    while (auto v = a.pop()) b.push(*v * 2);
    b.close();
  });
  long sum = 0, n = 0;
  while (auto v = b.pop()) sum += *v, ++n;
  s1.join();
  s2.join();
  EXPECT_EQ(n, 1000);
  EXPECT_EQ(sum, 999L * 1000L);
  EXPECT_LE(a.high_water(), 2u);
  EXPECT_LE(b.high_water(), 2u);
}
