// Anisotropic (Riemannian) Fast Marching on 2D grids with the Selling/Voronoi scheme
// (Mirebeau, "Riemannian fast-marching on Cartesian grids, using Voronoi's first reduction of
// quadratic forms", SINUM 2019): at each node the dual metric D = H⁻¹ is decomposed as
// Σ ρ_i e_i e_iᵀ with integer offsets e_i and ρ_i ≥ 0, giving a monotone, causal update
// Σ ρ_i (u − v_i)₊² = 1 however strong the anisotropy (the triangle update is not monotone then).
#pragma once
#include <cstdint>
#include <limits>
#include <vector>

namespace geodesia {

struct AnisotropicGridOptions {
  std::int64_t shape[2] = {1, 1};
  double spacing[2] = {1, 1};
  const double* metric = nullptr;  // (n, 2, 2) SPD tensors H per node, or a single (2, 2) when constant
  bool constant_metric = false;
  const std::uint8_t* mask = nullptr;
  double seed_radius = 3.0;
  double max_distance = std::numeric_limits<double>::infinity();
  std::vector<std::int64_t> targets;
};

struct AnisotropicGridResult {
  std::vector<double> distance;
  std::vector<std::int32_t> label;
  std::int64_t accepted = 0;
  int max_offset = 0;  // the largest stencil offset used (grows like √cond(H))
};

struct GridSeedPoint {
  double position[2];
  std::int32_t label;
};

AnisotropicGridResult anisotropic_grid_fast_marching(const std::vector<GridSeedPoint>& seeds,
                                                     const AnisotropicGridOptions& options);

// Selling's decomposition of a 2×2 SPD matrix (d00, d01, d11): weights rho[3] ≥ 0 and integer
// offsets e[3][2] with D = Σ rho_i e_i e_iᵀ. Throws std::invalid_argument if D is not SPD.
void selling_2d(double d00, double d01, double d11, double rho[3], int e[3][2]);

}  // namespace geodesia
