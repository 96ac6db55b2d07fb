// The Selling stencils of a Riemannian metric on a grid (Mirebeau, SINUM 2019): per node the
// weights and integer offsets of the rescaled dual metric D̃ = S⁻¹H⁻¹S⁻¹ = Σ ρ_k e_k e_kᵀ
// (S = diag(spacing), so offsets are in index units), and what a front needs to walk them:
// the (term, sign) bits whose neighbour lies in the grid, and which nodes reach which.
#pragma once
#include <algorithm>
#include <atomic>
#include <cstdint>
#include <exception>
#include <memory>
#include <vector>

#include "grid_anisotropic.h"

namespace geodesia {

// Per-node passes over grids this large (set-up, copies, the result pass) run on two threads.
constexpr std::int64_t kGridParallelNodes = std::int64_t(1) << 15;

// The (term, sign) bits of a node (bit(k, s) when x + s·e_k is in the grid and ρ_k > 0: 2K ≤ 12
// bits) and, above them, kIrregular for a node whose neighbourhood mixes stencils: it has a
// reverse list. Every other node is reached by its own stencil reversed.
struct StencilBits {
  static constexpr std::uint16_t kIrregular = 1u << 15;
  static constexpr int bit(int k, int sign) { return 2 * k + (sign > 0); }
};

template <int dim>
struct GridStencils {
  static constexpr int K = dim == 2 ? 3 : 6;  // terms: 3 in 2D, 6 in 3D
  // A node's stencil as the front reads it, in one record (32 bytes in 2D): its weights, its
  // offsets e_k and its inside bits. A visit then touches one line where separate arrays of
  // weights, steps and offsets cost three, and the set-up writes no array twice.
  struct alignas(8) Record {
    double rho[K];
    std::int8_t e[K][dim];
    std::uint16_t inside;
  };
  // An offset as a linear index step (row-major: the last axis has stride 1; s0, s1 the others).
  static std::int64_t linear_step(const std::int8_t* e, std::int64_t s0, std::int64_t s1) {
    return dim == 2 ? e[0] * s0 + e[1] : e[0] * s0 + e[1] * s1 + e[dim - 1];
  }

  std::int64_t n = 0, stride[3] = {1, 1, 1};
  bool constant = false;                // one stencil serves every node
  std::unique_ptr<Record[]> records;    // per node, or the one stencil
  std::vector<std::uint16_t> inside;    // per node when constant (else in the records)
  // Irregular nodes' reverse stencils: rev[rev_off[y] .. rev_off[y + 1]) reach y through their
  // (term, sign) bit rev_bit[i].
  std::vector<std::int32_t> rev_off, rev;
  std::vector<std::uint8_t> rev_bit;
  int max_offset = 0;           // the longest offset coordinate (grows like √cond(H))
  std::int64_t max_step = 0;    // the longest |linear step|
  std::int64_t irregular = 0;   // irregular nodes

  const Record& record(std::int64_t x) const { return records[constant ? 0 : x]; }
  unsigned inside_bits(std::int64_t x) const { return constant ? inside[x] : records[x].inside; }
  std::int64_t step(std::int64_t x, int k) const { return linear_step(record(x).e[k], stride[0], stride[1]); }
  // The node at x + sign · e_k, or -1 outside the grid (or for a zero-weight term).
  std::int64_t neighbour(std::int64_t x, int k, int sign) const {
    if (!(inside_bits(x) >> StencilBits::bit(k, sign) & 1)) return -1;
    return x + sign * step(x, k);
  }
};

// The stencils of options.metric on options' grid (dim = options.dim), on two threads for large
// grids. Throws std::invalid_argument naming the first node whose tensor is not symmetric
// positive definite, or whose offsets would be too long (anisotropy too strong).
template <int dim>
GridStencils<dim> grid_stencils(const AnisotropicGridOptions& options);

// The stencils of a varying 2D metric built ring by ring on a second thread while the front
// marches on the first: ring r is the set of nodes at Chebyshev distance r from a box (the
// seeds'), which the front leaves roughly in that order, so the set-up's time hides behind the
// march. Instead of reverse lists, an irregular node's reachers are found by scanning the nodes
// around it (they are few: the front does that itself). What the front may read once ring(y) +
// lag() < rings_done(): y's record with its irregular bit, and the records of every node within
// the longest offset of y. lag() is twice a bound on the offsets: a node's irregular bit may be
// set until the rings within one bound of it are made, and the front reads no record there.
//
// The bound on every offset coordinate: for an obtuse superbase of D (Σ b_k = 0, ⟨b_i, D b_j⟩
// ≤ 0), the triangle with sides b_0, b_1, b_2 in D's inner product has no obtuse angle and area
// ½√det D; its longest side c and shortest side s satisfy c · s / √2 ≤ 2 · area (the height onto
// c is at least s · sin 45°), and s ≥ √λ_min for a nonzero integer vector, so every ‖b_k‖_D ≤
// √(2 λ_max) and ‖b_k‖ ≤ √(2 κ(D)). The offsets are the b_k turned by 90°.
class RingStencils2D {
 public:
  using Record = GridStencils<2>::Record;
  // lo, hi: ring 0, a box of nodes (inclusive). Reads the metric once for its condition numbers.
  RingStencils2D(const AnisotropicGridOptions& o, const std::int64_t lo[2], const std::int64_t hi[2]);
  // Whether ring-by-ring building pays: offsets short enough that the front need not wait long.
  bool worthwhile() const { return bound_ <= kMaxBound; }
  int lag() const { return 2 * bound_; }
  std::int64_t ring_count() const { return rings_; }
  std::int64_t ring(std::int64_t x) const {
    const std::int64_t row = x / stride0_, col = x - row * stride0_;
    return std::max(std::max(std::max<std::int64_t>(0, lo_[0] - row), row - hi_[0]),
                    std::max(std::max<std::int64_t>(0, lo_[1] - col), col - hi_[1]));
  }
  // The helper thread's work: never throws (an error is kept for rethrow_if_failed).
  void build() noexcept;
  void stop() { stop_.store(true, std::memory_order_relaxed); }
  // Rings [0, rings_done) are final; -1 when building failed.
  std::int64_t rings_done() const { return done_.load(std::memory_order_acquire); }
  // The longest offset coordinate over the rings done (read after rings_done).
  int offset_so_far() const { return offset_so_far_.load(std::memory_order_relaxed); }
  const Record* records() const { return st_.records.get(); }
  // After build: the stencils (records, max_offset; no reverse lists), or the build's error.
  void rethrow_if_failed() const {
    if (error_) std::rethrow_exception(error_);
  }
  // An offset longer than the bound (never, by the bound above; a guard against round-off).
  bool overflowed() const { return overflow_; }
  const GridStencils<2>& stencils() const { return st_; }
  static constexpr int kMaxBound = 8;  // rings only below this bound on the offsets

 private:
  void build_rings();
  const AnisotropicGridOptions& o_;
  GridStencils<2> st_;
  std::unique_ptr<std::uint8_t[]> irregular_;
  std::int64_t lo_[2], hi_[2], stride0_, rings_ = 0;
  int bound_ = 0;
  std::atomic<std::int64_t> done_{0};
  std::atomic<int> offset_so_far_{0};
  std::atomic<bool> stop_{false};
  bool overflow_ = false;
  std::exception_ptr error_;
};

// Selling's decomposition of a dim × dim SPD matrix D (row-major, dim 2 or 3): weights rho ≥ 0
// and integer offsets e (rows of `dim` ints) with D = Σ rho_k e_k e_kᵀ. Returns the number of
// terms (3 in 2D, 6 in 3D). Throws std::invalid_argument if D is not SPD.
int selling(int dim, const double* D, double rho[6], int e[6][3]);

// The first bad tensor of n row-major dim × dim tensors (dim 2 or 3), for the Python boundary's
// error: {1, node} for a non-finite entry or an asymmetric pair (by the scale the stencils use),
// found over all nodes before {2, node} for the first tensor that is not positive definite;
// {0, -1} when all are SPD. (The per-node stencils check again.)
struct BadTensor {
  int kind;
  std::int64_t node;
};
BadTensor first_bad_tensor(const double* H, std::int64_t n, int dim);

}  // namespace geodesia
