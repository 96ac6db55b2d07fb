// Anisotropic (Riemannian) Fast Marching on 2D and 3D grids with the Selling/Voronoi scheme
// (Mirebeau, "Riemannian fast-marching on Cartesian grids, using Voronoi's first reduction of
// quadratic forms", SINUM 2019): at each node the dual metric D = H⁻¹ is decomposed as
// Σ ρ_i e_i e_iᵀ with integer offsets e_i and ρ_i ≥ 0 (3 terms in 2D, 6 in 3D), giving a
// monotone, causal update Σ ρ_i (u − v_i)₊² = 1 however strong the anisotropy (the triangle
// update is not monotone then).
#pragma once
#include <cstdint>
#include <limits>
#include <vector>

namespace geodesia {

struct AnisotropicGridOptions {
  int dim = 2;                              // 2 or 3
  std::int64_t shape[3] = {1, 1, 1};
  double spacing[3] = {1, 1, 1};
  const double* metric = nullptr;  // (n, d, d) SPD tensors H per node, or a single (d, d) when constant
  bool constant_metric = false;
  const std::uint8_t* mask = nullptr;
  double seed_radius = 3.0;
  double max_distance = std::numeric_limits<double>::infinity();
  std::vector<std::int64_t> targets;
  // 2D: build the stencils ring by ring beside the march where that pays (RingStencils2D);
  // false: the whole set-up first. The same answers either way (tests compare them).
  bool rings = true;
  int ring_offset_bound = 0;  // tests only: > 0 replaces the rings' proven bound on the offsets
};

struct AnisotropicGridResult {
  std::vector<double> distance;
  std::vector<std::int32_t> label;
  std::int64_t accepted = 0;
  // The longest stencil offset (grows like √cond(H)); with rings, over the stencils built before
  // the front stopped (all of them when it reached every node).
  int max_offset = 0;
  bool in_rings = false;  // the stencils were built beside the march
};

struct GridSeedPoint {
  double position[3];
  std::int32_t label;
};

AnisotropicGridResult anisotropic_grid_fast_marching(const std::vector<GridSeedPoint>& seeds,
                                                     const AnisotropicGridOptions& options);

}  // namespace geodesia
