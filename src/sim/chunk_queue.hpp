#pragma once
// The chunks of a threaded loop whose items are independent (the drift, the
// wall loop), handed out so that no thread idles while another has work left.
// Each thread takes the chunks of its own range from the front; a thread done
// with its own takes the others' last chunks. The ranges are cut by the
// threads' measured speeds (range_balance.hpp), but a virtual machine's core
// can slow down for one step: on the 2-core benchmark machine the two threads'
// times of one step differed by 14 us on average in the drift and by 8 us in
// the wall loop, of every step's 690 us.
//
// Which thread does a chunk never changes what the chunk computes: the loops
// that use this add nothing across chunks, or sum per block of particles and
// then over blocks in order, so their results do not depend on the threads.
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace demix {

class ChunkQueue {
 public:
  // Ranges bounds[t] .. bounds[t + 1] - 1, each in chunks of `chunk` items
  // from its start (its last chunk may be shorter).
  void reset(const std::vector<std::size_t>& bounds, std::size_t chunk) {
    const std::size_t ranges = bounds.size() - 1;
    if (ranges > capacity_) {
      cursors_ = std::make_unique<Cursor[]>(ranges);
      capacity_ = ranges;
    }
    bounds_ = bounds;
    chunk_ = chunk;
    for (std::size_t r = 0; r < ranges; ++r) {
      const std::uint64_t chunks = (bounds[r + 1] - bounds[r] + chunk - 1) / chunk;
      cursors_[r].front_back.store(chunks << 32, std::memory_order_relaxed);
    }
  }

  // The next chunk for thread t, begin .. end - 1: its own range's next from
  // the front, else another range's last. False when every chunk is taken.
  bool next(std::size_t t, std::size_t& begin, std::size_t& end) {
    const std::size_t ranges = bounds_.size() - 1;
    for (std::size_t k = 0; k < ranges; ++k) {
      const std::size_t r = (t + k) % ranges;
      std::uint64_t c;
      if (take(r, k == 0, c)) {
        begin = bounds_[r] + static_cast<std::size_t>(c) * chunk_;
        end = std::min(bounds_[r + 1], begin + chunk_);
        return true;
      }
    }
    return false;
  }

 private:
  // One word per range, the next chunk from the front (low half) and one past
  // the last chunk left (high half), so that both ends move by one
  // compare-and-swap and no chunk is taken twice.
  struct alignas(64) Cursor {
    std::atomic<std::uint64_t> front_back{0};
  };

  bool take(std::size_t r, bool front, std::uint64_t& chunk) {
    std::atomic<std::uint64_t>& word = cursors_[r].front_back;
    std::uint64_t now = word.load(std::memory_order_relaxed);
    for (;;) {
      const std::uint64_t f = now & 0xffffffffu, b = now >> 32;
      if (f >= b) return false;
      const std::uint64_t next = front ? (f + 1) | (b << 32) : f | ((b - 1) << 32);
      if (word.compare_exchange_weak(now, next, std::memory_order_relaxed)) {
        chunk = front ? f : b - 1;
        return true;
      }
    }
  }

  std::unique_ptr<Cursor[]> cursors_;
  std::size_t capacity_ = 0;
  std::vector<std::size_t> bounds_;
  std::size_t chunk_ = 1;
};

}  // namespace demix
