// The Selling stencils of a Riemannian metric on a grid (Mirebeau, SINUM 2019): per node the
// weights and integer offsets of the rescaled dual metric D̃ = S⁻¹H⁻¹S⁻¹ = Σ ρ_k e_k e_kᵀ
// (S = diag(spacing), so offsets are in index units), and what a front needs to walk them:
// the (term, sign) bits whose neighbour lies in the grid, and which nodes reach which.
#pragma once
#include <cstdint>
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
