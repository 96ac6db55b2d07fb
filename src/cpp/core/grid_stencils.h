// The Selling stencils of a Riemannian metric on a grid (Mirebeau, SINUM 2019): per node the
// weights and integer offsets of the rescaled dual metric D̃ = S⁻¹H⁻¹S⁻¹ = Σ ρ_k e_k e_kᵀ
// (S = diag(spacing), so offsets are in index units), and what a front needs to walk them:
// each offset as a linear index step, the (term, sign) bits whose neighbour lies in the grid,
// and which nodes reach which.
#pragma once
#include <cstdint>
#include <vector>

#include "grid_anisotropic.h"

namespace geodesia {

struct GridStencils {
  // Set in `inside` (above the 2K ≤ 12 (term, sign) bits) for a node whose neighbourhood mixes
  // stencils: it has a reverse list. Every other node is reached by its own stencil reversed.
  static constexpr std::uint16_t kIrregular = 1u << 15;
  static int bit(int k, int sign) { return 2 * k + (sign > 0); }

  int dim = 2, K = 3;  // K = 3 terms in 2D, 6 in 3D
  std::int64_t n = 0, stride[3] = {1, 1, 1};
  bool constant = false;              // one stencil serves every node
  std::vector<double> rho;            // K weights per stencil
  std::vector<std::int32_t> step;     // K per stencil: e_k as a linear index step (|step| < n < 2³¹)
  std::vector<std::int8_t> offs;      // 3K per stencil: e_k
  std::vector<std::uint16_t> inside;  // per node: bit(k, s) when x + s·e_k is in the grid and ρ_k > 0
  // Irregular nodes' reverse stencils: rev[rev_off[y] .. rev_off[y + 1]) reach y through their
  // (term, sign) bit rev_bit[i].
  std::vector<std::int32_t> rev_off, rev;
  std::vector<std::uint8_t> rev_bit;
  int max_offset = 0;           // the longest offset coordinate (grows like √cond(H))
  std::int64_t max_step = 0;    // the longest |step|
  std::int64_t irregular = 0;   // irregular nodes

  std::int64_t stencil(std::int64_t x) const { return constant ? 0 : x; }
  const std::int8_t* offset(std::int64_t x, int k) const { return &offs[3 * (K * stencil(x) + k)]; }
  // The node at x + sign · e_k, or -1 outside the grid (or for a zero-weight term).
  std::int64_t neighbour(std::int64_t x, int k, int sign) const {
    if (!(inside[x] >> bit(k, sign) & 1)) return -1;
    return x + sign * step[K * stencil(x) + k];
  }
};

// The stencils of options.metric on options' grid, on two threads for large grids. Throws
// std::invalid_argument naming the first node whose tensor is not symmetric positive definite,
// or whose offsets would be too long (anisotropy too strong).
GridStencils grid_stencils(const AnisotropicGridOptions& options);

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
