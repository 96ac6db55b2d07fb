// A 4-ary min-heap of (key, id) pairs with lazy deletion (no decrease-key): shallower than a
// binary heap, which matters when millions of entries pass through it.
#pragma once
#include <cstdint>
#include <utility>
#include <vector>

namespace geodesia {

template <class Id>
class DaryHeap {
 public:
  using Entry = std::pair<double, Id>;

  bool empty() const { return heap_.empty(); }
  std::size_t size() const { return heap_.size(); }
  const Entry& top() const { return heap_.front(); }

  void emplace(double key, Id id) {
    heap_.emplace_back(key, id);
    std::size_t at = heap_.size() - 1;
    const Entry moving = heap_[at];
    while (at > 0) {
      const std::size_t parent = (at - 1) / 4;
      if (!(moving < heap_[parent])) break;
      heap_[at] = heap_[parent];
      at = parent;
    }
    heap_[at] = moving;
  }

  void pop() {
    const Entry last = heap_.back();
    heap_.pop_back();
    if (heap_.empty()) return;
    const std::size_t n = heap_.size();
    std::size_t at = 0;
    while (true) {
      const std::size_t first = 4 * at + 1;
      if (first >= n) break;
      std::size_t best = first;
      const std::size_t end = first + 4 < n ? first + 4 : n;
      for (std::size_t c = first + 1; c < end; ++c)
        if (heap_[c] < heap_[best]) best = c;
      if (!(heap_[best] < last)) break;
      heap_[at] = heap_[best];
      at = best;
    }
    heap_[at] = last;
  }

 private:
  std::vector<Entry> heap_;
};

}  // namespace geodesia
