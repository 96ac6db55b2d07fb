// A radix heap (Ahuja, Mehlhorn, Orlin, Tarjan 1990) for non-negative double keys: a monotone
// priority queue — every key pushed must be >= the last key popped (Dijkstra-like fronts).
//
// Keys are compared by their IEEE bit patterns (monotone for doubles >= 0), read as digits of
// DigitBits bits. An entry waits in the bucket (L, v): L the highest digit where it differs
// from the last popped key, v its own digit there. Every key in a lower bucket is smaller, so a pop takes
// the lowest non-empty bucket and spreads it over the buckets below, around its smallest key.
// Pushes are appends and an entry moves about log(bucket size) / DigitBits times: far cheaper than
// sifting a comparison heap with thousands of entries, and no scattered position updates.
// No decrease-key: callers push again and skip stale entries when they come out. A key pushed
// below the last popped one (round-off in a causal update) is ordered as if equal to it and
// comes out lifted to it, unless KeepKeys (8 more bytes per entry) returns keys as pushed.
#pragma once
#include <cstdint>
#include <cstring>
#include <utility>
#include <vector>

namespace geodesia {

template <class Id, bool KeepKeys>
struct RadixEntry {
  std::uint64_t bits;  // the ordering key (lifted to the last popped)
  Id id;
  RadixEntry(std::uint64_t b, double, Id i) : bits(b), id(i) {}
  double key() const {
    double k;
    std::memcpy(&k, &bits, sizeof k);
    return k;
  }
};

template <class Id>
struct RadixEntry<Id, true> {
  std::uint64_t bits;
  double pushed;
  Id id;
  RadixEntry(std::uint64_t b, double k, Id i) : bits(b), pushed(k), id(i) {}
  double key() const { return pushed; }
};

// DigitBits: wider digits mean fewer moves per entry but more buckets to scan (8 suits grid
// fronts, where each entry otherwise moves ~3.5 times; 4 suits the exact solver's windows). A
// width that does not divide 64 gets a partial top level. Wider is not faster for the grid
// fronts: 12 bits made both marchers 35-55 % slower (each refill scans 6 times the words).
// ReleaseSpread: see `refill`.
template <class Id, bool KeepKeys = false, int DigitBits = 4, bool ReleaseSpread = false>
class RadixHeap {
 public:
  // quantum > 0 (KeepKeys only): keys are ordered by floor(key / quantum) instead of their bits.
  // Keys a few quanta apart then differ in low digits only, and an entry moves about
  // log16(spread / quantum) times instead of about 11 (keys within 1e-2 relative of each other);
  // keys within one quantum come out in no particular order.
  explicit RadixHeap(double quantum = 0) { reset(quantum); }

  // Empties the heap for a new front (with its own quantum), keeping its buckets' buffers.
  void reset(double quantum = 0) {
    for (auto& b : buckets_) b.clear();
    for (std::uint64_t& l : lowest_) l = ~std::uint64_t(0);
    for (std::uint64_t& w : occupied_) w = 0;
    last_ = 0;
    size_ = 0;
    inverse_quantum_ = KeepKeys && quantum > 0 ? 1 / quantum : 0;
  }

  bool empty() const { return size_ == 0; }
  std::size_t size() const { return size_; }

  void push(double key, Id id) {
    std::uint64_t bits = inverse_quantum_ > 0 ? quantize(key) : to_bits(key);
    if (bits < last_) bits = last_;
    put(Entry(bits, key, id));
    ++size_;
  }

  // Removes an entry with the smallest key and returns (key, id).
  std::pair<double, Id> pop() {
    if (buckets_[0].empty()) refill();
    const Entry e = buckets_[0].back();
    buckets_[0].pop_back();
    if (buckets_[0].empty()) occupied_[0] &= ~std::uint64_t(1);
    --size_;
    return {e.key(), e.id};
  }

  // An entry that comes out soon, to prefetch what it refers to: the next one when it is known,
  // else one of the lowest waiting bucket (nullptr when empty).
  const Id* likely_next() const {
    if (!buckets_[0].empty()) return &buckets_[0].back().id;
    for (int w = 0; w < kWords; ++w)
      if (occupied_[w]) return &buckets_[64 * w + lowest_bit(occupied_[w])].back().id;
    return nullptr;
  }

 private:
  using Entry = RadixEntry<Id, KeepKeys>;
  static constexpr int kDigitBits = DigitBits;
  static constexpr int kLevels = (64 + kDigitBits - 1) / kDigitBits;  // the top one may be partial
  static constexpr int kBuckets = 1 + (kLevels << kDigitBits);          // 257 for 4-bit digits
  static constexpr int kWords = (kBuckets + 63) / 64;

  std::uint64_t quantize(double key) const {
    const double q = key * inverse_quantum_;
    return q < 9.2e18 ? static_cast<std::uint64_t>(q) : std::uint64_t(9.2e18);  // inf and beyond: last
  }
  static std::uint64_t to_bits(double key) {
    std::uint64_t b;
    std::memcpy(&b, &key, sizeof b);
    return b;
  }
  static int highest_bit(std::uint64_t x) {  // x != 0
#if defined(__GNUC__)
    return 63 - __builtin_clzll(x);
#else
    int p = 0;
    while (x >>= 1) ++p;
    return p;
#endif
  }
  static int lowest_bit(std::uint64_t x) {  // x != 0
#if defined(__GNUC__)
    return __builtin_ctzll(x);
#else
    int p = 0;
    while (!(x & 1)) x >>= 1, ++p;
    return p;
#endif
  }

  int bucket_of(std::uint64_t bits) const {
    const std::uint64_t diff = bits ^ last_;
    if (diff == 0) return 0;
    const int level = highest_bit(diff) / kDigitBits;
    const int digit = static_cast<int>((bits >> (level * kDigitBits)) & ((1u << kDigitBits) - 1));
    return 1 + (level << kDigitBits) + digit;
  }

  void put(const Entry& e) {
    const int b = bucket_of(e.bits);
    buckets_[b].push_back(e);
    occupied_[b >> 6] |= std::uint64_t(1) << (b & 63);
    if (e.bits < lowest_[b]) lowest_[b] = e.bits;
  }

  // Spreads the lowest non-empty bucket over the buckets below it, around its smallest key.
  void refill() {
    int b = 0;
    for (int w = 0; w < kWords; ++w)
      if (occupied_[w]) {
        b = 64 * w + lowest_bit(occupied_[w]);
        break;
      }
    last_ = lowest_[b];
    lowest_[b] = ~std::uint64_t(0);
    occupied_[b >> 6] &= ~(std::uint64_t(1) << (b & 63));
    spill_.swap(buckets_[b]);
    for (const Entry& e : spill_) put(e);  // each lands in a bucket below b
    spill_.clear();
    // ReleaseSpread: a spread bucket's buffer is freed unless small. Kept, every bucket holds
    // its largest size ever, idle (the exact solver's queue: 34 times its peak entries on
    // fertility, half its sweep's memory); the grid marchers keep them (reallocating cost the
    // Riemannian one 10 %, and their value arrays dwarf the queue).
    if (ReleaseSpread && spill_.capacity() > 64) std::vector<Entry>().swap(spill_);
  }

  std::vector<Entry> buckets_[kBuckets];
  std::vector<Entry> spill_;  // the bucket being spread (keeps its capacity)
  std::uint64_t lowest_[kBuckets];  // the smallest key per bucket (all ones: empty)
  std::uint64_t occupied_[kWords] = {};
  std::uint64_t last_ = 0;
  std::size_t size_ = 0;
  double inverse_quantum_;
};

}  // namespace geodesia
