// A bucket queue for label-correcting fronts (Dial's buckets, first in first out inside each):
// keys are grouped by floor(key / width), buckets come out in order and a bucket's entries in
// the order they went in; a key below the current bucket joins it. Pushes and pops are O(1)
// appends and reads, against a sorted queue's moves; the front pays with some expansions out of
// order, which a label-correcting front repairs (a face improved later is expanded again).
#pragma once
#include <algorithm>
#include <cstdint>
#include <utility>
#include <vector>

namespace geodesia {

template <class Id>
class BucketQueue {
 public:
  // width > 0; reach: how many widths ahead of the current bucket a key may lie (one farther
  // goes in the farthest bucket and comes out early). Keeps the buckets' buffers.
  void reset(double width, double reach) {
    const std::size_t k = static_cast<std::size_t>(std::min(kMostBuckets, std::max(2.0, reach + 2)));
    buckets_.resize(k);
    for (auto& b : buckets_) b.clear();
    head_ = 0, size_ = 0, current_ = 0;
    width_ = width, inverse_ = 1 / width;
  }

  bool empty() const { return size_ == 0; }

  void push(double key, Id id) {
    const double at = key * inverse_;
    std::int64_t b = at < 9e18 ? static_cast<std::int64_t>(at) : current_;  // NaN and beyond: now
    b = std::min<std::int64_t>(std::max(b, current_), current_ + static_cast<std::int64_t>(buckets_.size()) - 1);
    buckets_[static_cast<std::size_t>(b) % buckets_.size()].push_back({key, id});
    ++size_;
  }

  // The oldest entry of the lowest non-empty bucket (the queue is not empty).
  std::pair<double, Id> pop() {
    for (;;) {
      auto& bucket = buckets_[static_cast<std::size_t>(current_) % buckets_.size()];
      if (head_ < bucket.size()) {
        --size_;
        return bucket[head_++];
      }
      bucket.clear();
      head_ = 0, ++current_;
    }
  }

  // The lower end of the bucket the last entry came from: what a stopping rule may compare (an
  // entry's own key may lie below it).
  double level() const { return static_cast<double>(current_) * width_; }

  // The entry that comes out next when it is in the current bucket (to prefetch), else nullptr.
  const Id* likely_next() const {
    const auto& bucket = buckets_[static_cast<std::size_t>(current_) % buckets_.size()];
    return head_ < bucket.size() ? &bucket[head_].second : nullptr;
  }

 private:
  static constexpr double kMostBuckets = 65536;
  std::vector<std::vector<std::pair<double, Id>>> buckets_;
  std::size_t head_ = 0, size_ = 0;
  std::int64_t current_ = 0;
  double width_ = 1, inverse_ = 1;
};

}  // namespace geodesia
