// Disjoint sets with path halving and union by index (the smaller index becomes the root, which
// keeps labelling deterministic).
#pragma once
#include <numeric>
#include <vector>

namespace geodesia {

template <class Index>
class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), Index(0)); }

  Index find(Index x) {
    while (parent_[x] != x) {
      parent_[x] = parent_[parent_[x]];
      x = parent_[x];
    }
    return x;
  }

  void unite(Index a, Index b) {
    a = find(a);
    b = find(b);
    if (a == b) return;
    if (a < b) parent_[b] = a; else parent_[a] = b;
  }

 private:
  std::vector<Index> parent_;
};

}  // namespace geodesia
