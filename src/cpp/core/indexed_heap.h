// A 4-ary min-heap of (key, item) pairs with decrease-key, for Dijkstra-like front propagation.
// Each item is in the heap at most once (no stale entries), and keys sit next to items so that
// sifting touches one contiguous array. Equal keys pop in a fixed order (deterministic).
#pragma once
#include <cstdint>
#include <vector>

namespace geodesia {

template <class Index>
class IndexedHeap {
 public:
  explicit IndexedHeap(std::size_t n_items) : position_(n_items, kAbsent) {}

  bool empty() const { return heap_.empty(); }
  Index top() const { return heap_.front().item; }
  bool contains(Index item) const { return position_[item] >= 0; }

  // Inserts the item, or lowers its key if the new key is smaller.
  void push_or_decrease(Index item, double key) {
    std::int64_t at = position_[item];
    if (at < 0) {
      at = static_cast<std::int64_t>(heap_.size());
      heap_.push_back({key, item});
    } else if (!less({key, item}, heap_[at])) {
      return;
    } else {
      heap_[at].key = key;
    }
    sift_up(at);
  }

  // Removes the smallest entry and returns it.
  std::pair<double, Index> pop() {
    const Entry top = heap_.front();
    position_[top.item] = kAbsent;
    const Entry last = heap_.back();
    heap_.pop_back();
    if (!heap_.empty()) {
      heap_[0] = last;
      sift_down(0);
    }
    return {top.key, top.item};
  }

 private:
  struct Entry {
    double key;
    Index item;
  };
  static constexpr std::int32_t kAbsent = -1;
  static constexpr std::int64_t kArity = 4;

  static bool less(const Entry& a, const Entry& b) { return a.key < b.key; }

  void sift_up(std::int64_t at) {
    const Entry moving = heap_[at];
    while (at > 0) {
      const std::int64_t parent = (at - 1) / kArity;
      if (!less(moving, heap_[parent])) break;
      heap_[at] = heap_[parent];
      position_[heap_[at].item] = static_cast<std::int32_t>(at);
      at = parent;
    }
    heap_[at] = moving;
    position_[moving.item] = static_cast<std::int32_t>(at);
  }

  void sift_down(std::int64_t at) {
    const Entry moving = heap_[at];
    const std::int64_t n = static_cast<std::int64_t>(heap_.size());
    while (true) {
      const std::int64_t first = at * kArity + 1;
      if (first >= n) break;
      std::int64_t best = first;
      const std::int64_t last = first + kArity < n ? first + kArity : n;
      for (std::int64_t c = first + 1; c < last; ++c)
        if (less(heap_[c], heap_[best])) best = c;
      if (!less(heap_[best], moving)) break;
      heap_[at] = heap_[best];
      position_[heap_[at].item] = static_cast<std::int32_t>(at);
      at = best;
    }
    heap_[at] = moving;
    position_[moving.item] = static_cast<std::int32_t>(at);
  }

  std::vector<Entry> heap_;
  std::vector<std::int32_t> position_;  // -1: not in the heap
};

}  // namespace geodesia
