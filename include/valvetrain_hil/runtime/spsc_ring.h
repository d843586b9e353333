// A bounded single-producer / single-consumer ring of preallocated slots: the real-time thread
// fills a slot in place (no allocation: every slot is a copy of a sized prototype) and the
// publisher thread reads it. Lock-free: one atomic index per side, acquire/release ordering.
#pragma once

#include <atomic>
#include <cstddef>
#include <vector>

namespace valvetrain_hil::runtime {

template <typename T>
class SpscRing {
 public:
  /// @param capacity slots usable at once; each slot starts as a copy of prototype
  SpscRing(std::size_t capacity, const T& prototype) : slots_(capacity + 1, prototype) {}
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  std::size_t capacity() const { return slots_.size() - 1; }

  // Producer side.
  /// The next free slot to fill, or nullptr when the ring is full.
  T* producer_slot() {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    const std::size_t next = advance(head);
    if (next == tail_.load(std::memory_order_acquire)) return nullptr;
    return &slots_[head];
  }
  /// Publishes the slot returned by producer_slot().
  void push() { head_.store(advance(head_.load(std::memory_order_relaxed)), std::memory_order_release); }

  // Consumer side.
  /// The oldest filled slot, or nullptr when the ring is empty.
  const T* consumer_slot() const {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return nullptr;
    return &slots_[tail];
  }
  /// Releases the slot returned by consumer_slot() to the producer.
  void pop() { tail_.store(advance(tail_.load(std::memory_order_relaxed)), std::memory_order_release); }

  /// Filled slots (either side; exact only when the other side is idle).
  std::size_t size() const {
    const std::size_t h = head_.load(std::memory_order_acquire), t = tail_.load(std::memory_order_acquire);
    return h >= t ? h - t : h + slots_.size() - t;
  }

 private:
  std::size_t advance(std::size_t i) const { return i + 1 == slots_.size() ? 0 : i + 1; }
  std::vector<T> slots_;
  alignas(64) std::atomic<std::size_t> head_{0};  // next slot the producer fills
  alignas(64) std::atomic<std::size_t> tail_{0};  // next slot the consumer reads
};

}  // namespace valvetrain_hil::runtime
