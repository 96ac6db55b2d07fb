#include "grid_anisotropic.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "indexed_heap.h"
#include "require.h"

namespace geodesia {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

inline double form(double d00, double d01, double d11, const int a[2], const int b[2]) {
  return d00 * a[0] * b[0] + d01 * (a[0] * b[1] + a[1] * b[0]) + d11 * a[1] * b[1];
}

}  // namespace

void selling_2d(double d00, double d01, double d11, double rho[3], int e[3][2]) {
  GEODESIA_REQUIRE(std::isfinite(d00) && std::isfinite(d01) && std::isfinite(d11) && d00 > 0 && d11 > 0 &&
                       d00 * d11 - d01 * d01 > 0,
                   "metric tensor is not symmetric positive definite");
  int b[3][2] = {{1, 0}, {0, 1}, {-1, -1}};
  // Superbase reduction: flip any acute pair until all three pairs are obtuse (D-angles ≥ 90°).
  for (int iter = 0; iter < 10000; ++iter) {
    bool changed = false;
    for (int i = 0; i < 3 && !changed; ++i)
      for (int j = i + 1; j < 3 && !changed; ++j)
        if (form(d00, d01, d11, b[i], b[j]) > 0) {
          const int k = 3 - i - j;
          const int bi[2] = {b[i][0], b[i][1]}, bj[2] = {b[j][0], b[j][1]};
          b[i][0] = -bi[0], b[i][1] = -bi[1];
          b[k][0] = bi[0] - bj[0], b[k][1] = bi[1] - bj[1];
          changed = true;
        }
    if (!changed) {
      for (int k = 0; k < 3; ++k) {
        const int i = (k + 1) % 3, j = (k + 2) % 3;
        rho[k] = -form(d00, d01, d11, b[i], b[j]);
        e[k][0] = -b[k][1], e[k][1] = b[k][0];  // b_k turned by 90°
      }
      return;
    }
  }
  GEODESIA_REQUIRE(false, "Selling's reduction did not converge (metric too anisotropic)");
}

AnisotropicGridResult anisotropic_grid_fast_marching(const std::vector<GridSeedPoint>& seeds,
                                                     const AnisotropicGridOptions& o) {
  const std::int64_t n0 = o.shape[0], n1 = o.shape[1];
  GEODESIA_REQUIRE(n0 >= 1 && n1 >= 1 && n0 * n1 < (std::int64_t(1) << 31), "grid shape is invalid");
  GEODESIA_REQUIRE(o.spacing[0] > 0 && o.spacing[1] > 0, "grid spacing must be > 0");
  GEODESIA_REQUIRE(o.metric != nullptr, "a metric is required");
  const std::int64_t n = n0 * n1;
  const double h0 = o.spacing[0], h1 = o.spacing[1];
  auto tensor = [&](std::int64_t i) { return o.metric + (o.constant_metric ? 0 : 4 * i); };
  // Per node: the stencil of the rescaled dual metric D̃ = S⁻¹ H⁻¹ S⁻¹ (S = diag(spacing)).
  std::vector<double> rho(3 * n);
  std::vector<std::int8_t> offs(6 * n);
  AnisotropicGridResult r;
  for (std::int64_t i = 0; i < n; ++i) {
    const double* H = (o.constant_metric && i > 0) ? nullptr : tensor(i);
    if (!H) {
      std::copy(rho.begin(), rho.begin() + 3, rho.begin() + 3 * i);
      std::copy(offs.begin(), offs.begin() + 6, offs.begin() + 6 * i);
      continue;
    }
    GEODESIA_REQUIRE(std::abs(H[1] - H[2]) <= 1e-12 * (std::abs(H[0]) + std::abs(H[3])), "metric at node " << i << " is not symmetric");
    const double det = H[0] * H[3] - H[1] * H[1];
    GEODESIA_REQUIRE(std::isfinite(det) && det > 0 && H[0] > 0, "metric at node " << i << " is not positive definite");
    const double d00 = H[3] / det / (h0 * h0), d01 = -H[1] / det / (h0 * h1), d11 = H[0] / det / (h1 * h1);
    double w[3];
    int e[3][2];
    selling_2d(d00, d01, d11, w, e);
    for (int k = 0; k < 3; ++k) {
      GEODESIA_REQUIRE(std::abs(e[k][0]) < 127 && std::abs(e[k][1]) < 127, "stencil offsets too long (anisotropy too strong)");
      rho[3 * i + k] = w[k];
      offs[6 * i + 2 * k] = static_cast<std::int8_t>(e[k][0]);
      offs[6 * i + 2 * k + 1] = static_cast<std::int8_t>(e[k][1]);
      r.max_offset = std::max({r.max_offset, std::abs(e[k][0]), std::abs(e[k][1])});
    }
  }
  auto blocked = [&](std::int64_t i) { return o.mask && o.mask[i]; };
  auto neighbour = [&](std::int64_t i, int k, int sign) -> std::int64_t {
    const std::int64_t a = i / n1 + sign * offs[6 * i + 2 * k], b = i % n1 + sign * offs[6 * i + 2 * k + 1];
    if (a < 0 || a >= n0 || b < 0 || b >= n1) return -1;
    return a * n1 + b;
  };
  // Reverse stencils: accepting y updates every x that has y among its ± offsets.
  std::vector<std::int32_t> rev_off(n + 1, 0), rev;
  for (std::int64_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k)
      for (int s = -1; s <= 1; s += 2) {
        const std::int64_t j = neighbour(i, k, s);
        if (j >= 0 && rho[3 * i + k] > 0) ++rev_off[j + 1];
      }
  for (std::int64_t i = 0; i < n; ++i) rev_off[i + 1] += rev_off[i];
  rev.resize(rev_off[n]);
  {
    std::vector<std::int32_t> cur(rev_off.begin(), rev_off.end() - 1);
    for (std::int64_t i = 0; i < n; ++i)
      for (int k = 0; k < 3; ++k)
        for (int s = -1; s <= 1; s += 2) {
          const std::int64_t j = neighbour(i, k, s);
          if (j >= 0 && rho[3 * i + k] > 0) rev[cur[j]++] = static_cast<std::int32_t>(i);
        }
  }

  r.distance.assign(n, kInf);
  r.label.assign(n, -1);
  std::vector<std::uint8_t> state(n, 0), frozen(n, 0);
  IndexedHeap<std::int32_t> heap(static_cast<std::size_t>(n));
  auto hnorm = [&](std::int64_t i, double dx, double dy) {  // ‖(dx, dy)‖ in H at node i (physical)
    const double* H = tensor(i);
    return std::sqrt(std::max(H[0] * dx * dx + 2 * H[1] * dx * dy + H[3] * dy * dy, 0.0));
  };
  for (const GridSeedPoint& s : seeds) {
    GEODESIA_REQUIRE(std::isfinite(s.position[0]) && std::isfinite(s.position[1]) && s.position[0] >= -0.5 &&
                         s.position[0] <= n0 - 0.5 && s.position[1] >= -0.5 && s.position[1] <= n1 - 0.5,
                     "seed is outside the grid");
    const std::int64_t near = std::min<std::int64_t>(n0 - 1, std::max<std::int64_t>(0, std::llround(s.position[0]))) * n1 +
                              std::min<std::int64_t>(n1 - 1, std::max<std::int64_t>(0, std::llround(s.position[1])));
    const int rad = static_cast<int>(std::ceil(o.seed_radius));
    for (std::int64_t a = std::max<std::int64_t>(0, std::llround(s.position[0]) - rad); a <= std::min<std::int64_t>(n0 - 1, std::llround(s.position[0]) + rad); ++a)
      for (std::int64_t b = std::max<std::int64_t>(0, std::llround(s.position[1]) - rad); b <= std::min<std::int64_t>(n1 - 1, std::llround(s.position[1]) + rad); ++b) {
        const double da = a - s.position[0], db = b - s.position[1];
        if (da * da + db * db > o.seed_radius * o.seed_radius + 1e-12) continue;
        const std::int64_t q = a * n1 + b;
        if (blocked(q)) continue;
        const double u = 0.5 * (hnorm(near, da * h0, db * h1) + hnorm(q, da * h0, db * h1));
        if (u < r.distance[q] && u <= o.max_distance) {
          r.distance[q] = u, r.label[q] = s.label, frozen[q] = 1, state[q] = 1;
          heap.push_or_decrease(static_cast<std::int32_t>(q), u);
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
  auto update = [&](std::int64_t x) {
    double v[3], w[3];
    std::int32_t lab = -1;
    double best = kInf;
    int m = 0;
    for (int k = 0; k < 3; ++k) {
      if (!(rho[3 * x + k] > 0)) continue;
      double vk = kInf;
      for (int s = -1; s <= 1; s += 2) {
        const std::int64_t y = neighbour(x, k, s);
        if (y >= 0 && state[y] == 2 && r.distance[y] < vk) {
          vk = r.distance[y];
          if (vk < best) best = vk, lab = r.label[y];
        }
      }
      if (std::isfinite(vk)) v[m] = vk, w[m] = rho[3 * x + k], ++m;
    }
    // Σ w_i (u − v_i)₊² = 1, causal sorted solve.
    for (int i = 1; i < m; ++i)
      for (int j = i; j > 0 && v[j] < v[j - 1]; --j) std::swap(v[j], v[j - 1]), std::swap(w[j], w[j - 1]);
    double a = 0, b = 0, g = 0, u = kInf;
    for (int i = 0; i < m; ++i) {
      if (i > 0 && u <= v[i]) break;
      a += w[i], b += w[i] * v[i], g += w[i] * v[i] * v[i];
      u = (b + std::sqrt(std::max(b * b - a * (g - 1), 0.0))) / a;
    }
    if (u < r.distance[x] && u <= o.max_distance) {
      r.distance[x] = u, r.label[x] = lab, state[x] = 1;
      heap.push_or_decrease(static_cast<std::int32_t>(x), u);
    }
  };
  while (!heap.empty()) {
    const std::int64_t y = heap.pop().second;
    state[y] = 2;
    ++r.accepted;
    if (!is_target.empty() && is_target[y] && --targets_left == 0) break;
    for (std::int32_t k = rev_off[y]; k < rev_off[y + 1]; ++k) {
      const std::int64_t x = rev[k];
      if (state[x] != 2 && !frozen[x] && !blocked(x)) update(x);
    }
  }
  for (std::int64_t i = 0; i < n; ++i)
    if (state[i] != 2 || r.distance[i] > o.max_distance) r.distance[i] = kInf, r.label[i] = -1;
  return r;
}

}  // namespace geodesia
