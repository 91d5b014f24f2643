// The chunk queue of the threaded loops (sim/chunk_queue.hpp): every item of
// every range is handed out exactly once, however the threads interleave; a
// thread takes its own range from the front and the others' from the back.
#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "sim/chunk_queue.hpp"

namespace demix {
namespace {

// Thread t's next chunk is begin .. end - 1.
void expect_next(ChunkQueue& q, std::size_t t, std::size_t begin, std::size_t end) {
  std::size_t b = 0, e = 0;
  ASSERT_TRUE(q.next(t, b, e)) << "thread " << t;
  EXPECT_EQ(b, begin) << "thread " << t;
  EXPECT_EQ(e, end) << "thread " << t;
}

TEST(ChunkQueue, OwnRangeFromTheFrontThenOthersFromTheBack) {
  ChunkQueue q;
  q.reset({0, 10, 25}, 4);  // range 0: 0-3, 4-7, 8-9; range 1: 10-13, 14-17, 18-21, 22-24
  expect_next(q, 0, 0, 4);
  expect_next(q, 1, 10, 14);
  expect_next(q, 0, 4, 8);
  expect_next(q, 0, 8, 10);  // a range's last chunk stops at the range's end
  // Range 0 is done: thread 0 now takes range 1's last chunks.
  expect_next(q, 0, 22, 25);
  expect_next(q, 1, 14, 18);
  expect_next(q, 0, 18, 22);
  std::size_t b, e;
  EXPECT_FALSE(q.next(1, b, e));
  EXPECT_FALSE(q.next(0, b, e));
}

TEST(ChunkQueue, EveryItemOnceUnderContention) {
  constexpr std::size_t kThreads = 4, kItems = 100003;
  ChunkQueue q;
  for (int round = 0; round < 20; ++round) {
    // Uneven ranges, so that most of the work is taken by other threads.
    q.reset({0, 7, 50000, 50001, kItems}, 3);
    std::vector<std::vector<std::size_t>> taken(kThreads);
    std::vector<std::thread> pool;
    for (std::size_t t = 0; t < kThreads; ++t)
      pool.emplace_back([&, t] {
        std::size_t b, e;
        while (q.next(t, b, e))
          for (std::size_t i = b; i < e; ++i) taken[t].push_back(i);
      });
    for (auto& th : pool) th.join();
    std::vector<int> seen(kItems, 0);
    for (const auto& list : taken)
      for (std::size_t i : list) ++seen[i];
    for (std::size_t i = 0; i < kItems; ++i) ASSERT_EQ(seen[i], 1) << "item " << i << ", round " << round;
  }
}

TEST(ChunkQueue, EmptyRangesGiveNothing) {
  ChunkQueue q;
  q.reset({0, 0, 0}, 8);
  std::size_t b, e;
  EXPECT_FALSE(q.next(0, b, e));
  EXPECT_FALSE(q.next(1, b, e));
}

}  // namespace
}  // namespace demix
