#include "grid_marching.h"

#include <algorithm>
#include <cmath>

#include "radix_heap.h"
#include "require.h"

namespace geodesia {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Solve Σ c_k (u − w_k)² = rhs over the causal subset: sort w ascending and add terms while the
// solution exceeds the next w (Rouy–Tourin). Returns inf if no term is available.
double causal_solve(double* w, double* c, int n, double rhs) {
  // insertion sort by w (n ≤ 3)
  for (int i = 1; i < n; ++i)
    for (int j = i; j > 0 && w[j] < w[j - 1]; --j) std::swap(w[j], w[j - 1]), std::swap(c[j], c[j - 1]);
  double a = 0, b = 0, g = 0, u = kInf;
  for (int m = 0; m < n; ++m) {
    if (!std::isfinite(w[m])) break;
    if (m > 0 && u <= w[m]) break;  // the next support is not upwind of the solution
    a += c[m];
    b += c[m] * w[m];
    g += c[m] * w[m] * w[m];
    const double disc = b * b - a * (g - rhs);
    u = (b + std::sqrt(std::max(disc, 0.0))) / a;  // Δ < 0 only by round-off here
  }
  return u;
}

}  // namespace

GridResult grid_fast_marching(const std::vector<GridSeed>& seeds, const GridOptions& o) {
  GEODESIA_REQUIRE(o.dim == 2 || o.dim == 3, "grid dimension must be 2 or 3");
  GEODESIA_REQUIRE(o.order == 1 || o.order == 2, "order must be 1 or 2");
  std::int64_t n = 1;
  for (int k = 0; k < o.dim; ++k) {
    GEODESIA_REQUIRE(o.shape[k] >= 1 && o.shape[k] < (std::int64_t(1) << 31), "grid shape is invalid");
    GEODESIA_REQUIRE(std::isfinite(o.spacing[k]) && o.spacing[k] > 0, "grid spacing must be > 0");
    n *= o.shape[k];
  }
  GEODESIA_REQUIRE(n < (std::int64_t(1) << 31), "grid too large (2^31 nodes at most)");
  if (o.cost)
    for (std::int64_t i = 0; i < n; ++i)
      GEODESIA_REQUIRE(std::isfinite(o.cost[i]) && o.cost[i] > 0, "cost at node " << i << " is " << o.cost[i]);
  const int d = o.dim;
  std::int64_t stride[3] = {1, 1, 1};
  for (int k = d - 2; k >= 0; --k) stride[k] = stride[k + 1] * o.shape[k + 1];
  auto W = [&](std::int64_t i) { return o.cost ? o.cost[i] : 1.0; };
  auto blocked = [&](std::int64_t i) { return o.mask && o.mask[i]; };

  GridResult r;
  r.distance.assign(n, kInf);
  r.label.assign(n, -1);
  // One byte per node (one cache line touched per neighbour): the state in the low bits (0 far,
  // 1 front, 2 computed), then "frozen" (an exact seed value) and "blocked" (an obstacle).
  constexpr std::uint8_t kState = 3, kComputed = 2, kFront = 1, kFrozen = 4, kBlocked = 8;
  std::vector<std::uint8_t> flags(n, 0);
  if (o.mask)
    for (std::int64_t i = 0; i < n; ++i) flags[i] = o.mask[i] ? kBlocked : 0;
  auto computed = [&](std::int64_t i) { return (flags[i] & kState) == kComputed; };
  RadixHeap<std::int32_t> heap;  // a node is pushed again when its value drops; stale entries are skipped
  GEODESIA_REQUIRE(!o.heuristic || (o.targets.size() == 1 && o.targets[0] >= 0 && o.targets[0] < n),
                   "the A* heuristic needs exactly one target inside the grid");
  // Lower bound of the remaining distance to the target: W_min times the straight length.
  double w_min = 1;
  if (o.heuristic && o.cost) {
    w_min = kInf;
    for (std::int64_t i = 0; i < n; ++i) w_min = std::min(w_min, o.cost[i]);
  }
  auto bound = [&](std::int64_t i) {
    if (!o.heuristic) return 0.0;
    double s2 = 0;
    for (int k = 0; k < d; ++k) {
      const double dk = double((i / stride[k]) % o.shape[k] - (o.targets[0] / stride[k]) % o.shape[k]) * o.spacing[k];
      s2 += dk * dk;
    }
    return o.heuristic_weight * w_min * std::sqrt(s2);
  };


  // Exact seeds: nodes within seed_radius cells of each point get W-averaged straight distances.
  for (const GridSeed& s : seeds) {
    std::int64_t lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    for (int k = 0; k < d; ++k) {
      GEODESIA_REQUIRE(std::isfinite(s.position[k]) && s.position[k] >= -0.5 && s.position[k] <= o.shape[k] - 0.5,
                       "seed coordinate " << s.position[k] << " is outside the grid");
      lo[k] = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::ceil(s.position[k] - o.seed_radius)));
      hi[k] = std::min<std::int64_t>(o.shape[k] - 1, static_cast<std::int64_t>(std::floor(s.position[k] + o.seed_radius)));
    }
    std::int64_t nearest = 0;
    for (int k = 0; k < d; ++k)
      nearest += std::min<std::int64_t>(o.shape[k] - 1, std::max<std::int64_t>(0, std::llround(s.position[k]))) * stride[k];
    const double wp = W(nearest);
    for (std::int64_t a = lo[0]; a <= hi[0]; ++a)
      for (std::int64_t b = lo[1]; b <= hi[1]; ++b)
        for (std::int64_t c = (d == 3 ? lo[2] : 0); c <= (d == 3 ? hi[2] : 0); ++c) {
          const std::int64_t idx[3] = {a, b, c};
          double dist2 = 0, cells2 = 0;
          std::int64_t lin = 0;
          for (int k = 0; k < d; ++k) {
            const double delta = idx[k] - s.position[k];
            dist2 += delta * delta * o.spacing[k] * o.spacing[k];
            cells2 += delta * delta;
            lin += idx[k] * stride[k];
          }
          if (cells2 > o.seed_radius * o.seed_radius + 1e-12 || blocked(lin)) continue;
          if (o.mask) {  // the straight segment from the seed must not cross an obstacle
            bool hidden = false;
            const int steps = static_cast<int>(std::ceil(4 * std::sqrt(cells2))) + 1;
            for (int t = 1; t <= steps && !hidden; ++t) {
              std::int64_t cell = 0;
              for (int k = 0; k < d; ++k) {
                const double x = s.position[k] + (idx[k] - s.position[k]) * t / steps;
                cell += std::min<std::int64_t>(o.shape[k] - 1, std::max<std::int64_t>(0, std::llround(x))) * stride[k];
              }
              hidden = blocked(cell);
            }
            if (hidden) continue;
          }
          const double u = 0.5 * (wp + W(lin)) * std::sqrt(dist2);
          if (u < r.distance[lin] && u <= o.max_distance) {
            r.distance[lin] = u;
            r.label[lin] = s.label;
            flags[lin] = static_cast<std::uint8_t>((flags[lin] & ~kState) | kFrozen | kFront);
            heap.push(u + bound(lin), static_cast<std::int32_t>(lin));
          }
        }
  }
  std::vector<std::uint8_t> is_target;
  std::size_t targets_left = 0;
  if (!o.targets.empty()) {
    is_target.assign(n, 0);
    for (std::int64_t t : o.targets) {
      GEODESIA_REQUIRE(t >= 0 && t < n, "target " << t << " is out of range");
      targets_left += !is_target[t];
      is_target[t] = 1;
    }
  }

  const double h2inv[3] = {1 / (o.spacing[0] * o.spacing[0]), 1 / (o.spacing[1] * o.spacing[1]),
                           1 / (o.spacing[2] * o.spacing[2])};
  // Grid coordinates of node i (divisions are costly: done once per accepted node, and the
  // neighbours' coordinates derived from them): d − 1 of them, 32-bit (n < 2³¹).
  auto coords = [&](std::int64_t i, std::int64_t* x) {
    std::uint32_t rest = static_cast<std::uint32_t>(i);
    for (int k = 0; k + 1 < d; ++k) {
      const std::uint32_t q = rest / static_cast<std::uint32_t>(stride[k]);
      x[k] = q;
      rest -= q * static_cast<std::uint32_t>(stride[k]);
    }
    x[d - 1] = rest;
  };
  // First-order value of node i (coordinates xi) from its Computed neighbours; also the label of
  // the best support.
  auto first_order = [&](std::int64_t i, const std::int64_t* xi, std::int32_t* label) {
    double w[3], c[3];
    int m = 0;
    double best = kInf;
    std::int32_t lab = -1;
    for (int k = 0; k < d; ++k) {
      const std::int64_t x = xi[k];
      double v = kInf;
      for (int side = -1; side <= 1; side += 2) {
        const std::int64_t y = x + side;
        if (y < 0 || y >= o.shape[k]) continue;
        const std::int64_t j = i + side * stride[k];
        if (!computed(j)) continue;
        if (r.distance[j] < v) v = r.distance[j];
        if (r.distance[j] < best) best = r.distance[j], lab = r.label[j];
      }
      if (std::isfinite(v)) w[m] = v, c[m] = h2inv[k], ++m;
    }
    if (label) *label = lab;
    return m ? causal_solve(w, c, m, W(i) * W(i)) : kInf;
  };
  // Second-order value (Sethian's upwind differences) where two upwind nodes are Computed and
  // monotone; falls back to the first-order value when the quadratic misbehaves.
  auto second_order = [&](std::int64_t i, const std::int64_t* xi, double first) {
    double w[3], c[3];
    int m = 0;
    double max_support = -kInf;
    for (int k = 0; k < d; ++k) {
      const std::int64_t x = xi[k];
      double v1 = kInf, v2 = kInf;
      for (int side = -1; side <= 1; side += 2) {
        const std::int64_t y = x + side;
        if (y < 0 || y >= o.shape[k]) continue;
        const std::int64_t j = i + side * stride[k];
        if (!computed(j) || !(r.distance[j] < v1)) continue;
        v1 = r.distance[j];
        v2 = kInf;
        const std::int64_t y2 = x + 2 * side;
        if (y2 >= 0 && y2 < o.shape[k]) {
          const std::int64_t j2 = i + 2 * side * stride[k];
          if (computed(j2) && r.distance[j2] <= v1) v2 = r.distance[j2];
        }
      }
      if (!std::isfinite(v1)) continue;
      if (std::isfinite(v2)) {
        w[m] = (4 * v1 - v2) / 3, c[m] = 2.25 * h2inv[k];
      } else {
        w[m] = v1, c[m] = h2inv[k];
      }
      max_support = std::max(max_support, v1);
      ++m;
    }
    if (!m) return first;
    const double u = causal_solve(w, c, m, W(i) * W(i));
    if (!std::isfinite(u) || u < max_support - 1e-12 * std::abs(u)) {
      ++r.second_order_fallbacks;
      return first;
    }
    return u;
  };

  if (o.factored)
    for (std::size_t k = 0; k < seeds.size(); ++k)
      GEODESIA_REQUIRE(seeds[k].label == static_cast<std::int32_t>(k), "factoring needs seed k to carry label k");
  // Factored updates: u = T0 τ with T0 = |x − s| (physical) for the seed s of the label given.
  auto seed_distance = [&](const std::int64_t* x, std::int32_t label, double* grad) {
    const GridSeed& s = seeds[static_cast<std::size_t>(label)];
    double t2 = 0, dx[3] = {0, 0, 0};
    for (int k = 0; k < d; ++k) dx[k] = (x[k] - s.position[k]) * o.spacing[k], t2 += dx[k] * dx[k];
    const double t0 = std::sqrt(t2);
    if (grad)
      for (int k = 0; k < d; ++k) grad[k] = t0 > 0 ? dx[k] / t0 : 0.0;
    return t0;
  };
  // Σ_k (α_k τ − β_k)² = W² over a subset of axes, the smallest consistent root (each used axis
  // must see u grow away from its upwind neighbour), minimised over the subsets; inf if none.
  auto factored_solve = [&](const double* alpha, const double* beta, const double* sign, const double* v, int m,
                            double t0, double w2) {
    double best = kInf;
    for (int subset = 1; subset < (1 << m); ++subset) {
      double a = 0, b = 0, c = -w2;
      for (int k = 0; k < m; ++k)
        if (subset >> k & 1) a += alpha[k] * alpha[k], b += alpha[k] * beta[k], c += beta[k] * beta[k];
      const double disc = b * b - a * c;
      if (!(a > 0) || disc < 0) continue;
      const double tau = (b + std::sqrt(disc)) / a;
      const double u = t0 * tau;
      bool ok = u < best;
      for (int k = 0; k < m && ok; ++k)
        if (subset >> k & 1) ok = sign[k] * (alpha[k] * tau - beta[k]) >= -1e-12 * std::abs(beta[k]) && u >= v[k];
      if (ok) best = u;
    }
    return best;
  };
  // The factored value of node i (coordinates xi) for `label`'s seed, first or second order.
  auto factored_value = [&](std::int64_t i, const std::int64_t* xi, std::int32_t label, int order) {
    double g[3];
    const double t0 = seed_distance(xi, label, g);
    if (!(t0 > 1e-12)) return kInf;
    double alpha[3], beta[3], sign[3], v[3];
    int m = 0;
    for (int k = 0; k < d; ++k) {
      double best_v = kInf, a = 0, b = 0, sg = 0;
      for (int side = -1; side <= 1; side += 2) {
        const std::int64_t y = xi[k] + side;
        if (y < 0 || y >= o.shape[k]) continue;
        const std::int64_t j = i + side * stride[k];
        // Only supports of this seed: τ = u / T0 means nothing for another seed's front.
        if (!computed(j) || r.label[j] != label || !(r.distance[j] < best_v)) continue;
        std::int64_t xj[3] = {xi[0], xi[1], xi[2]};
        xj[k] = y;
        const double tj = seed_distance(xj, label, nullptr);
        if (!(tj > 1e-12)) continue;
        const double tau1 = r.distance[j] / tj, h = o.spacing[k];
        const double s = -side;  // the neighbour is upwind on the −s side: ∂u/∂x_k ≈ s (u − u_j)/h
        best_v = r.distance[j], sg = s;
        a = g[k] + s * t0 / h, b = s * t0 * tau1 / h;
        const std::int64_t y2 = xi[k] + 2 * side;
        if (order == 2 && y2 >= 0 && y2 < o.shape[k]) {
          const std::int64_t j2 = i + 2 * side * stride[k];
          std::int64_t x2[3] = {xi[0], xi[1], xi[2]};
          x2[k] = y2;
          const double t2 = seed_distance(x2, label, nullptr);
          if (computed(j2) && r.label[j2] == label && r.distance[j2] <= r.distance[j] && t2 > 1e-12) {
            const double tau2 = r.distance[j2] / t2;
            a = g[k] + s * 1.5 * t0 / h, b = s * t0 * (4 * tau1 - tau2) / (2 * h);
          }
        }
      }
      if (std::isfinite(best_v)) alpha[m] = a, beta[m] = b, sign[m] = sg, v[m] = best_v, ++m;
    }
    return m ? factored_solve(alpha, beta, sign, v, m, t0, W(i) * W(i)) : kInf;
  };

  // Replaces (u, label) of node j by the best first-order factored value over the seeds of j's
  // Computed neighbours, when there is one.
  auto best_factored = [&](std::int64_t j, const std::int64_t* xj, double& u, std::int32_t& label) {
    std::int32_t tried[6];
    int n_tried = 0;
    double best = kInf;
    std::int32_t best_label = label;
    for (int k = 0; k < d; ++k)
      for (int side = -1; side <= 1; side += 2) {
        const std::int64_t y = xj[k] + side;
        if (y < 0 || y >= o.shape[k]) continue;
        const std::int64_t jj = j + side * stride[k];
        if (!computed(jj) || std::find(tried, tried + n_tried, r.label[jj]) != tried + n_tried) continue;
        tried[n_tried++] = r.label[jj];  // each seed once (neighbours mostly share one)
        const double uf = factored_value(j, xj, r.label[jj], 1);
        if (uf < best) best = uf, best_label = r.label[jj];
      }
    if (std::isfinite(best)) u = best, label = best_label;
  };

  while (!heap.empty()) {
    const std::int64_t i = heap.pop().second;
    if (computed(i)) continue;  // a stale entry: the node was accepted through a smaller key
    std::int64_t xi[3] = {0, 0, 0};
    coords(i, xi);
    if (o.order == 2 && !(flags[i] & kFrozen)) {
      if (o.factored) {
        const double u = factored_value(i, xi, r.label[i], 2);
        if (std::isfinite(u) && u <= r.distance[i] * (1 + 1e-3)) r.distance[i] = u;
        else ++r.second_order_fallbacks;
      } else {
        r.distance[i] = second_order(i, xi, r.distance[i]);
      }
    }
    flags[i] = static_cast<std::uint8_t>((flags[i] & ~kState) | kComputed);
    ++r.accepted;
    if (!is_target.empty() && is_target[i] && --targets_left == 0) break;
    for (int k = 0; k < d; ++k) {
      const std::int64_t x = xi[k];
      for (int side = -1; side <= 1; side += 2) {
        const std::int64_t y = x + side;
        if (y < 0 || y >= o.shape[k]) continue;
        const std::int64_t j = i + side * stride[k];
        if (computed(j) || (flags[j] & (kFrozen | kBlocked))) continue;
        std::int32_t lab;
        std::int64_t xj[3] = {xi[0], xi[1], xi[2]};
        xj[k] = y;
        double u = first_order(j, xj, &lab);
        if (o.factored && lab >= 0) best_factored(j, xj, u, lab);
        if (u < r.distance[j] && u <= o.max_distance) {
          r.distance[j] = u;
          r.label[j] = lab;
          flags[j] = static_cast<std::uint8_t>((flags[j] & ~kState) | kFront);
          heap.push(u + bound(j), static_cast<std::int32_t>(j));
        }
      }
    }
  }
  for (std::int64_t i = 0; i < n; ++i)
    if (!computed(i) || r.distance[i] > o.max_distance) r.distance[i] = kInf, r.label[i] = -1;
  return r;
}

}  // namespace geodesia
