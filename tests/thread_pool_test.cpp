// The threads behind parallel_for (core/thread_pool.hpp): every index once,
// a static loop's index on the same thread every time, loops inside loops
// inline, exceptions brought back to the caller, sleeping threads woken, and a
// forked child that starts its own threads.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <future>
#include <stdexcept>
#include <thread>
#include <vector>

#include "core/parallel.hpp"

namespace demix {
namespace {

// A lost wake-up hangs rather than fails: the body runs on a thread of its
// own, and a test that has not finished in a minute ends the test program.
template <class F>
void within_a_minute(F&& body) {
  std::promise<void> done;
  std::future<void> finished = done.get_future();
  std::thread([&] {
    body();
    done.set_value();
  }).detach();
  if (finished.wait_for(std::chrono::minutes(1)) != std::future_status::ready) {
    std::fprintf(stderr, "a loop did not finish within a minute: a thread was not woken\n");
    std::_Exit(1);
  }
}

TEST(ThreadPool, EveryIndexRunsOnceInBothSchedules) {
  for (const Schedule schedule : {Schedule::Static, Schedule::Dynamic})
    for (const int threads : {2, 3, 5})
      for (const std::size_t n : {std::size_t{2}, std::size_t{3}, std::size_t{7}, std::size_t{1000}}) {
        std::vector<std::atomic<int>> calls(n);
        parallel_for(
            threads, n, [&](std::size_t i) { calls[i].fetch_add(1); }, schedule);
        for (std::size_t i = 0; i < n; ++i) ASSERT_EQ(calls[i].load(), 1) << "index " << i << " of " << n;
      }
}

TEST(ThreadPool, AStaticIndexStaysOnItsThread) {
  // RangeBalance measures each thread's speed by its index: index t must be
  // the same thread from one loop to the next.
  std::vector<std::thread::id> first(3), now(3);
  parallel_for(3, 3, [&](std::size_t t) { first[t] = std::this_thread::get_id(); });
  EXPECT_NE(first[0], first[1]);
  EXPECT_NE(first[1], first[2]);
  EXPECT_EQ(first[0], std::this_thread::get_id());  // the caller takes index 0
  for (int loop = 0; loop < 200; ++loop) {
    parallel_for(3, 3, [&](std::size_t t) { now[t] = std::this_thread::get_id(); });
    ASSERT_EQ(now, first) << "loop " << loop;
  }
}

TEST(ThreadPool, ALoopInsideALoopRunsInline) {
  std::vector<std::atomic<int>> calls(4 * 10);
  parallel_for(2, 4, [&](std::size_t i) {
    const auto outer = std::this_thread::get_id();
    parallel_for(2, 10, [&](std::size_t k) {
      EXPECT_EQ(std::this_thread::get_id(), outer);
      calls[i * 10 + k].fetch_add(1);
    });
  });
  for (auto& c : calls) EXPECT_EQ(c.load(), 1);
}

TEST(ThreadPool, AnExceptionReachesTheCallerAfterEveryCallReturned) {
  // A thread stops at the call that throws (its later indices are not
  // called); the caller gets the exception only once no call is running, for
  // the loop's body refers to the caller's stack.
  std::atomic<int> running{0}, done{0};
  EXPECT_THROW(parallel_for(2, 64,
                            [&](std::size_t i) {
                              running.fetch_add(1);
                              std::this_thread::sleep_for(std::chrono::microseconds(50));
                              running.fetch_sub(1);
                              if (i == 40) throw std::runtime_error("index 40");
                              done.fetch_add(1);
                            }),
               std::runtime_error);
  EXPECT_EQ(running.load(), 0);
  const int when_thrown = done.load();
  EXPECT_GE(when_thrown, 32 + 8);  // the other thread's whole share, and this one's up to index 40
  std::this_thread::sleep_for(std::chrono::milliseconds(5));
  EXPECT_EQ(done.load(), when_thrown);
  // The pool is free again.
  std::atomic<int> after{0};
  parallel_for(2, 8, [&](std::size_t) { after.fetch_add(1); });
  EXPECT_EQ(after.load(), 8);
}

void sleeping_threads_wake() {
  std::atomic<int> calls{0};
  for (int round = 0; round < 3; ++round) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // past the spin: the threads sleep
    std::vector<std::thread::id> who(2);
    parallel_for(2, 2, [&](std::size_t t) {
      who[t] = std::this_thread::get_id();
      calls.fetch_add(1);
    });
    EXPECT_NE(who[0], who[1]);
  }
  EXPECT_EQ(calls.load(), 6);
}

TEST(ThreadPool, SleepingThreadsWakeForTheNextLoop) {
  within_a_minute([] { sleeping_threads_wake(); });
}

TEST(ThreadPool, ManyShortLoopsInARow) {
  // The handover between loops of different thread counts: a thread left
  // out of one loop must not take the next one's job for its own.
  within_a_minute([] {
    std::atomic<long> sum{0};
    long expected = 0;
    for (int loop = 0; loop < 5000; ++loop) {
      const int threads = 2 + loop % 3;
      const std::size_t n = 1 + static_cast<std::size_t>(loop % 5);
      parallel_for(threads, n, [&](std::size_t i) { sum.fetch_add(static_cast<long>(i) + 1); });
      expected += static_cast<long>(n * (n + 1) / 2);
    }
    EXPECT_EQ(sum.load(), expected);
  });
}

TEST(ThreadPool, AThreadLeftOutOfManyLoopsStillTakesItsPart) {
  // A thread left out of many loops in a row (each thread's own counter is
  // bumped only for the loops it is in) comes back as the same thread and is
  // woken; a hang fails through the watchdog.
  within_a_minute([] {
    std::vector<std::thread::id> who(3);
    parallel_for(3, 3, [&](std::size_t t) { who[t] = std::this_thread::get_id(); });
    // 3,000 loops: the left-out thread has slept long before the last (it
    // sleeps after 0.2 ms), and on a loaded machine, where each loop waits
    // for a core (three threads on two cores spin not at all: about 2 ms a
    // loop with three other busy processes), they still end well within
    // the minute; 100,000 did not.
    for (int loop = 0; loop < 3000; ++loop) parallel_for(2, 2, [](std::size_t) {});
    std::vector<std::thread::id> again(3);
    parallel_for(3, 3, [&](std::size_t t) { again[t] = std::this_thread::get_id(); });
    EXPECT_EQ(again, who);
  });
}

TEST(ThreadPool, ACallerThatWaitsLongIsWoken) {
  // The other thread's call outlasts the caller's spin: the caller sleeps and
  // the last count-down wakes it.
  within_a_minute([] {
    for (int round = 0; round < 5; ++round) {
      std::atomic<int> calls{0};
      parallel_for(2, 2, [&](std::size_t t) {
        if (t == 1) std::this_thread::sleep_for(std::chrono::milliseconds(5));
        calls.fetch_add(1);
      });
      EXPECT_EQ(calls.load(), 2);
    }
  });
}

TEST(ThreadPool, TwoCallersAtOnceBothFinish) {
  // One holds the pool; the other's loops then run inline on its own thread.
  std::atomic<long> sums[2] = {0, 0};
  auto caller = [&](int c) {
    for (int loop = 0; loop < 2000; ++loop)
      parallel_for(2, 4, [&](std::size_t i) { sums[c].fetch_add(static_cast<long>(i)); });
  };
  std::thread a(caller, 0), b(caller, 1);
  a.join();
  b.join();
  EXPECT_EQ(sums[0].load(), 2000L * 6);
  EXPECT_EQ(sums[1].load(), 2000L * 6);
}

TEST(ThreadPool, AForkedChildStartsItsOwnThreads) {
#if defined(__SANITIZE_THREAD__)
  GTEST_SKIP() << "ThreadSanitizer does not support threads started after a fork of a threaded process";
#endif
  parallel_for(2, 2, [](std::size_t) {});  // the parent's threads exist
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::atomic<int> calls{0};
    parallel_for(2, 16, [&](std::size_t) { calls.fetch_add(1); });
    ::_exit(calls.load() == 16 ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

}  // namespace
}  // namespace demix
