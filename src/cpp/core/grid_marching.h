// Isotropic Fast Marching on regular 2D/3D grids (Sethian 1996; Rouy & Tourin 1992): solves
// |∇u| = W(x) in physical units with per-axis spacing, first- or second-order upwind updates,
// exact sub-grid point seeds, obstacles, labels and early stopping.
#pragma once
#include <cstdint>
#include <limits>
#include <vector>

namespace geodesia {

struct GridSeed {
  double position[3];  // index coordinates (row, column[, slice]), fractional allowed
  std::int32_t label;
};

struct GridOptions {
  int dim = 2;
  std::int64_t shape[3] = {1, 1, 1};
  double spacing[3] = {1, 1, 1};
  const double* cost = nullptr;        // W per node (> 0), C order; null: W = 1
  const std::uint8_t* mask = nullptr;  // nonzero: obstacle
  int order = 2;                       // 1 or 2
  double seed_radius = 3.0;            // nodes within this many cells of a seed (and visible from it) are set exactly
  double max_distance = std::numeric_limits<double>::infinity();
  std::vector<std::int64_t> targets;   // stop once all are accepted
  // A* (Peyré & Cohen §3.2): with one target, accept by value + W_min · straight distance to it
  // (a lower bound), so the front grows towards the target and stops there.
  // The bound is scaled by heuristic_weight ∈ (0, 1]: 1 visits least, smaller values keep more
  // supports around the path (the front is too thin for the Eikonal update at 1).
  bool heuristic = false;
  double heuristic_weight = 1.0;
  // Source factoring (Fomel, Luo & Zhao 2009): solve for τ = u / T0 with T0 the straight distance
  // to the node's seed (its label's), so the point source's singularity leaves the unknown: exact
  // for a constant cost, and first/second order as on a smooth problem elsewhere.
  bool factored = false;
};

struct GridResult {
  std::vector<double> distance;
  std::vector<std::int32_t> label;
  std::int64_t accepted = 0;
  std::int64_t second_order_fallbacks = 0;  // nodes where the second-order solve was rejected
};

GridResult grid_fast_marching(const std::vector<GridSeed>& seeds, const GridOptions& options);

}  // namespace geodesia
