#include "grid_anisotropic.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <type_traits>

#include "radix_heap.h"
#include "require.h"
#include "split_range.h"
#include "zeroed_pages.h"

namespace geodesia {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::int64_t kParallelNodes = 1 << 15;  // set-up loops this long run on two threads

template <int dim>
bool is_spd(const double* D) {
  for (int i = 0; i < dim * dim; ++i)
    if (!std::isfinite(D[i])) return false;
  if (dim == 2) return D[0] > 0 && D[0] * D[3] - D[1] * D[2] > 0;
  const double m2 = D[0] * D[4] - D[1] * D[3];
  const double det = D[0] * (D[4] * D[8] - D[5] * D[7]) - D[1] * (D[3] * D[8] - D[5] * D[6]) +
                     D[2] * (D[3] * D[7] - D[4] * D[6]);
  return D[0] > 0 && m2 > 0 && det > 0;
}

// H⁻¹ of a symmetric dim × dim matrix (row-major), by cofactors.
template <int dim>
void invert(const double* H, double* out) {
  if (dim == 2) {
    const double inv = 1 / (H[0] * H[3] - H[1] * H[2]);
    out[0] = H[3] * inv, out[1] = -H[1] * inv, out[2] = -H[2] * inv, out[3] = H[0] * inv;
    return;
  }
  const double c00 = H[4] * H[8] - H[5] * H[7], c01 = H[5] * H[6] - H[3] * H[8], c02 = H[3] * H[7] - H[4] * H[6];
  const double inv = 1 / (H[0] * c00 + H[1] * c01 + H[2] * c02);
  out[0] = c00 * inv, out[3] = c01 * inv, out[6] = c02 * inv;
  out[1] = (H[2] * H[7] - H[1] * H[8]) * inv, out[4] = (H[0] * H[8] - H[2] * H[6]) * inv,
  out[7] = (H[1] * H[6] - H[0] * H[7]) * inv;
  out[2] = (H[1] * H[5] - H[2] * H[4]) * inv, out[5] = (H[2] * H[3] - H[0] * H[5]) * inv,
  out[8] = (H[0] * H[4] - H[1] * H[3]) * inv;
}

}  // namespace

namespace {

// f[i][j] = ⟨b_i, D b_j⟩ for i < j ≤ dim, through D b_j once per vector.
template <int dim>
void pair_forms(const double* D, const int b[4][3], double f[4][4]) {
  double Db[4][3];
  for (int j = 0; j <= dim; ++j)
    for (int r = 0; r < dim; ++r) {
      double s = 0;
      for (int c = 0; c < dim; ++c) s += D[dim * r + c] * b[j][c];
      Db[j][r] = s;
    }
  for (int i = 0; i <= dim; ++i)
    for (int j = i + 1; j <= dim; ++j) {
      double s = 0;
      for (int r = 0; r < dim; ++r) s += b[i][r] * Db[j][r];
      f[i][j] = s;
    }
}

// Selling's reduction, in place: from a superbase b (dim + 1 integer vectors summing to zero)
// to an obtuse one, ⟨b_i, D b_j⟩ ≤ 0 for i ≠ j, by flips that each strictly lower Σ‖b_i‖²_D;
// f: its pair forms. Neighbouring nodes of a smooth metric share their superbase, so starting
// from the previous node's usually needs no flip at all.
template <int dim>
void reduce_superbase(const double* D, int b[4][3], double f[4][4]) {
  const int m = dim + 1;
  for (int iter = 0;; ++iter) {
    GEODESIA_REQUIRE(iter < 10000, "Selling's reduction did not converge (metric too anisotropic)");
    pair_forms<dim>(D, b, f);
    int fi = -1, fj = -1;
    for (int i = 0; i < m && fi < 0; ++i)
      for (int j = i + 1; j < m; ++j)
        if (f[i][j] > 0) { fi = i, fj = j; break; }
    if (fi < 0) return;
    // b_i ← −b_i and every other b_k (k ≠ j) gains b_i: twice in 2D (b_k ← b_i − b_j), once in 3D,
    // so the vectors still sum to zero.
    const int bi[3] = {b[fi][0], b[fi][1], b[fi][2]};
    const int gain = dim == 2 ? 2 : 1;
    for (int a = 0; a < 3; ++a) b[fi][a] = -bi[a];
    for (int k = 0; k < m; ++k)
      if (k != fi && k != fj)
        for (int a = 0; a < 3; ++a) b[k][a] += gain * bi[a];
    for (int k = 0; k < m; ++k)
      for (int a = 0; a < dim; ++a)
        GEODESIA_REQUIRE(std::abs(b[k][a]) < (1 << 20), "Selling's reduction diverged (metric too anisotropic)");
  }
}

template <int dim>
void canonical_superbase(int b[4][3]) {
  for (int k = 0; k < 4; ++k)
    for (int a = 0; a < 3; ++a) b[k][a] = k == a && k < dim ? 1 : k == dim && a < dim ? -1 : 0;
}

// D = Σ ρ_k e_k e_kᵀ from an obtuse superbase b and its pair forms f.
template <int dim>
int decompose(const int b[4][3], const double f[4][4], double rho[6], int e[6][3]) {
  if (dim == 2) {  // ρ_k = −⟨b_i, D b_j⟩ with e_k = b_k turned by 90°
    for (int k = 0; k < 3; ++k) {
      const int i = (k + 1) % 3, j = (k + 2) % 3;
      rho[k] = -f[std::min(i, j)][std::max(i, j)];
      e[k][0] = -b[k][1], e[k][1] = b[k][0], e[k][2] = 0;
    }
    return 3;
  }
  int t = 0;  // ρ_ij = −⟨b_i, D b_j⟩ with e_ij = b_k × b_l ({i, j, k, l} = {0, 1, 2, 3})
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j, ++t) {
      int kl[2], c = 0;
      for (int q = 0; q < 4; ++q)
        if (q != i && q != j) kl[c++] = q;
      const int* u = b[kl[0]];
      const int* v = b[kl[1]];
      rho[t] = -f[i][j];
      e[t][0] = u[1] * v[2] - u[2] * v[1], e[t][1] = u[2] * v[0] - u[0] * v[2], e[t][2] = u[0] * v[1] - u[1] * v[0];
    }
  return 6;
}

}  // namespace

namespace {

template <int dim>
int selling_of(const double* D, double rho[6], int e[6][3]) {
  GEODESIA_REQUIRE(is_spd<dim>(D), "metric tensor is not symmetric positive definite");
  int b[4][3];
  double f[4][4];
  canonical_superbase<dim>(b);
  reduce_superbase<dim>(D, b, f);
  return decompose<dim>(b, f, rho, e);
}

}  // namespace

int selling(int dim, const double* D, double rho[6], int e[6][3]) {
  GEODESIA_REQUIRE(dim == 2 || dim == 3, "Selling's decomposition is for 2×2 or 3×3 matrices");
  return dim == 2 ? selling_of<2>(D, rho, e) : selling_of<3>(D, rho, e);
}

namespace {

template <int dim>
AnisotropicGridResult march_on_grid(const std::vector<GridSeedPoint>& seeds, const AnisotropicGridOptions& o) {
  std::int64_t n = 1;
  for (int a = 0; a < dim; ++a) {
    GEODESIA_REQUIRE(o.shape[a] >= 1 && o.shape[a] < (std::int64_t(1) << 31), "grid shape is invalid");
    GEODESIA_REQUIRE(o.spacing[a] > 0 && std::isfinite(o.spacing[a]), "grid spacing must be > 0");
    n *= o.shape[a];
    GEODESIA_REQUIRE(n < (std::int64_t(1) << 31), "grid shape is invalid");
  }
  GEODESIA_REQUIRE(o.metric != nullptr, "a metric is required");
  const int dd = dim * dim;
  constexpr int K = dim == 2 ? 3 : 6;
  std::int64_t stride[3] = {1, 1, 1};
  for (int a = dim - 2; a >= 0; --a) stride[a] = stride[a + 1] * o.shape[a + 1];
  auto tensor = [&](std::int64_t i) { return o.metric + (o.constant_metric ? 0 : dd * i); };
  // Per node (one node when the metric is constant): the stencil of the rescaled dual metric
  // D̃ = S⁻¹ H⁻¹ S⁻¹ (S = diag(spacing)), so that offsets are in index units — its weights, its
  // terms as linear index steps, and (for the obstacles' segment tests only) its offsets —
  // and per node a bit per (term, sign) whose neighbour x ± e_k lies inside the grid and has
  // a positive weight: the front then never divides an index back into coordinates.
  const std::int64_t n_stencils = o.constant_metric ? 1 : n;
  std::vector<double> rho;
  std::vector<std::int32_t> step;  // |offset| < n < 2³¹
  std::vector<std::int8_t> offs;
  std::vector<std::uint16_t> inside;
  assign_on_huge_pages(rho, static_cast<std::size_t>(K * n_stencils), 0.0);
  assign_on_huge_pages(step, static_cast<std::size_t>(K * n_stencils), 0);
  assign_on_huge_pages(offs, static_cast<std::size_t>(K * 3 * n_stencils), std::int8_t(0));
  assign_on_huge_pages(inside, static_cast<std::size_t>(n), std::uint16_t(0));
  auto bit = [](int k, int sign) { return 2 * k + (sign > 0); };  // per (term, sign)
  auto inside_bits = [&](const std::int64_t* c, const double* w, const int (*e)[3]) {
    unsigned bits = 0;
    for (int k = 0; k < K; ++k)
      for (int s = -1; s <= 1; s += 2) {
        bool in = w[k] > 0;
        for (int a = 0; a < dim; ++a) {
          const std::int64_t ca = c[a] + s * e[k][a];
          in = in && ca >= 0 && ca < o.shape[a];
        }
        bits |= unsigned(in) << bit(k, s);
      }
    return static_cast<std::uint16_t>(bits);
  };
  double scale[9];  // 1 / (h_a h_b)
  for (int a = 0; a < dim; ++a)
    for (int b = 0; b < dim; ++b) scale[dim * a + b] = 1 / (o.spacing[a] * o.spacing[b]);
  AnisotropicGridResult r;
  int longest[2] = {0, 0};  // per half of the nodes: the longest offset coordinate
  // Node i's stencil from the superbase `base` (then node i's, the next node's start).
  auto decompose_at = [&](std::int64_t i, int base[4][3], double* w, int (*e)[3], int& longest) {
    const double* H = tensor(i);
    for (int a = 0; a < dim; ++a)
      for (int b = a + 1; b < dim; ++b)
        GEODESIA_REQUIRE(std::abs(H[dim * a + b] - H[dim * b + a]) <= 1e-12 * (std::abs(H[0]) + std::abs(H[dd - 1])),
                         "metric at node " << i << " is not symmetric");
    GEODESIA_REQUIRE(is_spd<dim>(H), "metric at node " << i << " is not positive definite");
    double D[9];
    invert<dim>(H, D);
    for (int a = 0; a < dd; ++a) D[a] *= scale[a];
    double f[4][4];
    reduce_superbase<dim>(D, base, f);  // D is SPD with H (up to rounding: the reduction is guarded)
    decompose<dim>(base, f, w, e);
    for (int k = 0; k < K; ++k) {
      rho[K * i + k] = w[k];
      std::int64_t d = 0;
      for (int a = 0; a < 3; ++a) {
        GEODESIA_REQUIRE(std::abs(e[k][a]) < 127, "stencil offsets too long (anisotropy too strong)");
        offs[3 * (K * i + k) + a] = static_cast<std::int8_t>(e[k][a]);
        longest = std::max(longest, std::abs(e[k][a]));
        if (a < dim) d += e[k][a] * stride[a];
      }
      step[K * i + k] = static_cast<std::int32_t>(d);
    }
  };
  double w[6];  // a constant metric's one stencil
  int e[6][3], base[4][3];
  canonical_superbase<dim>(base);
  if (o.constant_metric) {
    decompose_at(0, base, w, e, longest[0]);
  } else {
    for_halves(n, kParallelNodes, [&](std::int64_t begin, std::int64_t end, int half) {
      double node_w[6];
      int node_e[6][3], start[4][3], node_longest = 0;  // a local: no false sharing
      canonical_superbase<dim>(start);
      std::int64_t c[3] = {0, 0, 0};  // node i's coordinates, advanced with i
      for (int a = 0; a < dim; ++a) c[a] = (begin / stride[a]) % o.shape[a];
      for (std::int64_t i = begin; i < end; ++i) {
        decompose_at(i, start, node_w, node_e, node_longest);
        inside[i] = inside_bits(c, node_w, node_e);
        for (int a = dim - 1; a >= 0 && ++c[a] == o.shape[a]; --a) c[a] = 0;
      }
      longest[half] = node_longest;
    });
  }
  r.max_offset = std::max(longest[0], longest[1]);
  if (o.constant_metric) {  // w and e: the one stencil; the bits whose offset stays inside, per axis
    std::vector<std::uint16_t> along[3];
    for (int a = 0; a < dim; ++a) {
      along[a].resize(static_cast<std::size_t>(o.shape[a]));
      for (std::int64_t x = 0; x < o.shape[a]; ++x) {
        unsigned bits = 0;
        for (int k = 0; k < K; ++k)
          for (int s = -1; s <= 1; s += 2)
            bits |= unsigned(w[k] > 0 && x + s * e[k][a] >= 0 && x + s * e[k][a] < o.shape[a]) << bit(k, s);
        along[a][x] = static_cast<std::uint16_t>(bits);
      }
    }
    std::int64_t c[3] = {0, 0, 0};  // node i's coordinates, advanced with i
    for (std::int64_t i = 0; i < n; ++i) {
      unsigned bits = along[0][c[0]] & along[1][c[1]];
      if (dim == 3) bits &= along[2][c[2]];
      inside[i] = static_cast<std::uint16_t>(bits);
      for (int a = dim - 1; a >= 0 && ++c[a] == o.shape[a]; --a) c[a] = 0;
    }
  }
  auto stencil = [&](std::int64_t i) { return o.constant_metric ? 0 : i; };
  auto blocked = [&](std::int64_t i) { return o.mask && o.mask[i]; };
  auto term = [&](std::int64_t at, int k) { return &offs[3 * (K * stencil(at) + k)]; };
  // The node at x + sign · e_k, or -1 outside the grid (or for a zero-weight term).
  auto neighbour = [&](std::int64_t x, int k, int sign) -> std::int64_t {
    if (!(inside[x] >> bit(k, sign) & 1)) return -1;
    return x + sign * step[K * stencil(x) + k];
  };
  // Accepting y updates every x that has y among its ± offsets. A constant metric needs no list
  // of them (x = y ∓ e_k), nor does a *regular* node: one whose every node within the longest
  // offset R shares its stencil (offsets in the same order, the same zero weights), since the
  // nodes reaching it are then exactly y ∓ e_k(y). Smooth metrics share their superbase over
  // wide regions (the warm-started reduction keeps its order too), so most nodes are regular,
  // flagged in their inside bits; the others get reverse lists.
  constexpr std::uint16_t kIrregular = 1u << 15;  // above the 2K ≤ 12 (term, sign) bits
  std::vector<std::int32_t> rev_off, rev;
  std::vector<std::uint8_t> rev_bit;  // rev[i] reaches y through its (term, sign) bit rev_bit[i]
  if (!o.constant_metric) {
    const int R = r.max_offset;
    auto same_stencil = [&](std::int64_t x, std::int64_t y) {
      for (int k = 0; k < K; ++k) {
        if ((rho[K * x + k] > 0) != (rho[K * y + k] > 0)) return false;
        for (int a = 0; a < dim; ++a)
          if (offs[3 * (K * x + k) + a] != offs[3 * (K * y + k) + a]) return false;
      }
      return true;
    };
    // Bit a of change[x]: x and x + 1_a differ. Spread over the box of pairs inside [y − R, y + R]
    // (x_a ∈ [y_a − R, y_a + R − 1], x_b ∈ [y_b − R, y_b + R]) by one OR filter per axis.
    std::vector<std::uint8_t> change(static_cast<std::size_t>(n), 0), spread(static_cast<std::size_t>(n));
    for_halves(n, kParallelNodes, [&](std::int64_t begin, std::int64_t end, int) {
      std::int64_t c[3] = {0, 0, 0};
      for (int a = 0; a < dim; ++a) c[a] = (begin / stride[a]) % o.shape[a];
      for (std::int64_t x = begin; x < end; ++x) {
        for (int a = 0; a < dim; ++a)
          if (c[a] + 1 < o.shape[a] && !same_stencil(x, x + stride[a])) change[x] |= std::uint8_t(1u << a);
        for (int a = dim - 1; a >= 0 && ++c[a] == o.shape[a]; --a) c[a] = 0;
      }
    });
    // out[y] = OR of in[y + t·stride_b] over t ∈ [−R, R] (the +R end without `drop_at_end`'s bit).
    auto or_filter = [&](const std::vector<std::uint8_t>& in, std::vector<std::uint8_t>& out, int b, unsigned drop_at_end) {
      for_halves(n, kParallelNodes, [&](std::int64_t begin, std::int64_t end, int) {
        // y's coordinate b, and how far y is into its run of stride_b nodes with that coordinate
        std::int64_t cb = (begin / stride[b]) % o.shape[b], run = begin % stride[b];
        for (std::int64_t y = begin; y < end; ++y) {
          unsigned bits = 0;
          const std::int64_t lo = std::max<std::int64_t>(-R, -cb), hi = std::min<std::int64_t>(R, o.shape[b] - 1 - cb);
          for (std::int64_t t = lo; t <= hi; ++t) bits |= in[y + t * stride[b]] & (t == R ? ~drop_at_end : ~0u);
          out[y] = static_cast<std::uint8_t>(bits);
          if (++run == stride[b]) run = 0, cb = cb + 1 == o.shape[b] ? 0 : cb + 1;
        }
      });
    };
    std::int64_t n_irregular = 0;
    if (R > 0) {
      for (int b = 0; b < dim; ++b) {
        or_filter(change, spread, b, 1u << b);
        change.swap(spread);
      }
      for (std::int64_t y = 0; y < n; ++y)
        if (change[y]) inside[y] |= kIrregular, ++n_irregular;
      r.irregular = n_irregular;
    }
    if (n_irregular > 0) {
      // The xs that may reach an irregular node: within R of one.
      for (std::int64_t y = 0; y < n; ++y) change[y] = (inside[y] & kIrregular) != 0;
      for (int b = 0; b < dim; ++b) {
        or_filter(change, spread, b, 0);
        change.swap(spread);
      }
      const std::vector<std::uint8_t>& near = change;
      std::int64_t reach = 0;
      for (std::int32_t d : step) reach = std::max<std::int64_t>(reach, std::abs(std::int64_t(d)));
      assign_on_huge_pages(rev_off, static_cast<std::size_t>(n) + 1, 0);
      std::vector<std::int32_t> cur;  // the next free entry of each y's list
      for (int pass = 0; pass < 2; ++pass) {
        if (pass == 1) {
          for (std::int64_t i = 0; i < n; ++i) rev_off[i + 1] += rev_off[i];
          assign_on_huge_pages(rev, static_cast<std::size_t>(rev_off[n]), 0);
          assign_on_huge_pages(rev_bit, static_cast<std::size_t>(rev_off[n]), std::uint8_t(0));
          cur.assign(rev_off.begin(), rev_off.end() - 1);
        }
        // Each half of the ys on its own thread: the xs reaching a half lie within the longest
        // step of it.
        for_halves(n, kParallelNodes, [&](std::int64_t begin, std::int64_t end, int) {
          const std::int64_t first = std::max<std::int64_t>(0, begin - reach), last = std::min(n, end + reach);
          for (std::int64_t i = first; i < last; ++i) {
            if (!near[i]) continue;
            for (int k = 0; k < K; ++k)
              for (int s = -1; s <= 1; s += 2) {
                const std::int64_t j = neighbour(i, k, s);
                if (j < begin || j >= end || !(inside[j] & kIrregular)) continue;  // also j = -1: none
                if (pass == 0) {
                  ++rev_off[j + 1];
                } else {
                  rev_bit[cur[j]] = static_cast<std::uint8_t>(bit(k, s));
                  rev[cur[j]++] = static_cast<std::int32_t>(i);
                }
              }
          }
        });
      }
    }
  }

  // Whether the segment p → q (index coordinates) touches a blocked cell — the closed box of
  // half-width ½ around a blocked node — other than q's own: exact slab tests over the
  // segment's bounding box. Long stencil offsets would otherwise jump over thin obstacles, and
  // a diagonal step may not squeeze between two blocked cells that touch at a corner.
  auto segment_blocked = [&](const double* p, const double* q) {
    std::int64_t lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
    for (int a = 0; a < dim; ++a) {
      lo[a] = std::max<std::int64_t>(0, std::llround(std::floor(std::min(p[a], q[a]) - 0.5)));
      hi[a] = std::min<std::int64_t>(o.shape[a] - 1, std::llround(std::ceil(std::max(p[a], q[a]) + 0.5)));
    }
    for (std::int64_t i0 = lo[0]; i0 <= hi[0]; ++i0)
      for (std::int64_t i1 = lo[1]; i1 <= hi[1]; ++i1)
        for (std::int64_t i2 = lo[2]; i2 <= hi[2]; ++i2) {
          const std::int64_t c[3] = {i0, i1, i2};
          const std::int64_t cell = i0 * stride[0] + i1 * stride[1] + (dim == 3 ? i2 : 0);
          if (!blocked(cell)) continue;
          bool at_q = true;
          double t0 = 0, t1 = 1;
          for (int a = 0; a < dim && t0 <= t1; ++a) {
            at_q = at_q && std::llround(q[a]) == c[a];
            const double d = q[a] - p[a], b0 = c[a] - 0.5 - 1e-9 - p[a], b1 = c[a] + 0.5 + 1e-9 - p[a];
            if (std::abs(d) < 1e-300) {
              if (b0 > 0 || b1 < 0) t0 = 2;  // parallel and outside the slab
            } else {
              const double u0 = b0 / d, u1 = b1 / d;
              t0 = std::max(t0, std::min(u0, u1)), t1 = std::min(t1, std::max(u0, u1));
            }
          }
          if (t0 <= t1 && !at_q) return true;
        }
    return false;
  };
  // Per node, a bit per (term, sign) whose segment to the neighbour is blocked.
  std::vector<std::uint16_t> hidden;
  if (o.mask) {
    hidden.assign(static_cast<std::size_t>(n), 0);
    for (std::int64_t x = 0; x < n; ++x) {
      if (blocked(x)) continue;
      double px[3] = {0, 0, 0};
      std::int64_t rest = x;
      for (int a = 0; a < dim; ++a) px[a] = double(rest / stride[a]), rest %= stride[a];
      for (int k = 0; k < K; ++k)
        for (int s = -1; s <= 1; s += 2) {
          const std::int8_t* e = term(x, k);
          if (neighbour(x, k, s) < 0) continue;
          double py[3] = {0, 0, 0};
          for (int a = 0; a < dim; ++a) py[a] = px[a] + s * e[a];
          if (segment_blocked(px, py)) hidden[x] |= static_cast<std::uint16_t>(1u << bit(k, s));
        }
    }
  }

  // One double per node: the accepted value (≥ 0) or the negated tentative one (−inf: far).
  // A tentative −0.0 (a seed exactly on a node) reads as 0: it is frozen, so that is final.
  std::vector<double> value;
  assign_on_huge_pages(value, static_cast<std::size_t>(n), -kInf);
  assign_on_huge_pages(r.label, static_cast<std::size_t>(n), -1);
  constexpr std::uint8_t kComputed = 1, kFrozen = 2, kDeferred = 4;  // kDeferred: see push_or_defer
  std::vector<std::uint8_t> flags;
  assign_on_huge_pages(flags, static_cast<std::size_t>(n), std::uint8_t(0));
  RadixHeap<std::int32_t, false, 8> heap;  // stale entries are skipped when they come out
  auto hnorm = [&](std::int64_t i, const double* v) {  // ‖v‖ in H at node i (physical units)
    const double* H = tensor(i);
    double s = 0;
    for (int a = 0; a < dim; ++a)
      for (int b = 0; b < dim; ++b) s += H[dim * a + b] * v[a] * v[b];
    return std::sqrt(std::max(s, 0.0));
  };
  const int rad = static_cast<int>(std::ceil(o.seed_radius));
  for (const GridSeedPoint& s : seeds) {
    std::int64_t lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0}, near = 0;
    for (int a = 0; a < dim; ++a) {
      GEODESIA_REQUIRE(std::isfinite(s.position[a]) && s.position[a] >= -0.5 && s.position[a] <= o.shape[a] - 0.5,
                       "seed is outside the grid");
      const std::int64_t c = std::min<std::int64_t>(o.shape[a] - 1, std::max<std::int64_t>(0, std::llround(s.position[a])));
      near += c * stride[a];
      lo[a] = std::max<std::int64_t>(0, c - rad), hi[a] = std::min<std::int64_t>(o.shape[a] - 1, c + rad);
    }
    // Nodes within seed_radius get the exact constant-metric distance, averaged between the
    // metric at the seed and at the node.
    for (std::int64_t i0 = lo[0]; i0 <= hi[0]; ++i0)
      for (std::int64_t i1 = lo[1]; i1 <= hi[1]; ++i1)
        for (std::int64_t i2 = lo[2]; i2 <= hi[2]; ++i2) {
          const std::int64_t c[3] = {i0, i1, i2};
          double delta[3] = {0, 0, 0}, r2 = 0;
          std::int64_t q = 0;
          for (int a = 0; a < dim; ++a) {
            const double da = c[a] - s.position[a];
            r2 += da * da, delta[a] = da * o.spacing[a], q += c[a] * stride[a];
          }
          if (r2 > o.seed_radius * o.seed_radius + 1e-12 || blocked(q)) continue;
          const double node[3] = {double(i0), double(i1), double(i2)};
          if (o.mask && segment_blocked(s.position, node)) continue;  // not in straight sight of the seed
          const double u = 0.5 * (hnorm(near, delta) + hnorm(q, delta));
          if (u < -value[q] && u <= o.max_distance) {
            value[q] = -u, r.label[q] = s.label, flags[q] = kFrozen;
            heap.push(u, static_cast<std::int32_t>(q));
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
  // Labels are only worth their reads and writes when the seeds carry different labels.
  bool track_labels = false;
  for (const GridSeedPoint& s : seeds) track_labels = track_labels || s.label != seeds.front().label;
  // Accepted values come in increasing order, so a node's supports arrive sorted: the first
  // accepted neighbour of a term is its minimum, and the causal solve of Σ ρ_k (u − v_k)₊² = 1
  // over sorted supports (add each while the solution exceeds it) becomes incremental — each
  // node in the front keeps the sums Σρ, Σρv, Σρv² of its causal terms, and an arriving
  // support adds one term and one root, or nothing (its term already has a smaller support,
  // or it does not undercut the solution, which only decreases). Same operations in the same
  // order as the full solve, without re-reading the stencil or sorting it.
  struct Sums {
    double a, b, g, u;   // Σρ, Σρv, Σρv² over the causal terms; the solution u
    std::uint32_t seen;  // the terms that have had a support
  };
  auto march = [&](auto n_terms) {
    constexpr int T = decltype(n_terms)::value;
    constexpr int kAhead = 3;
    std::vector<Sums> pool;  // the front's sums, a slot per node from its first support to acceptance
    std::vector<std::int32_t> free_slots, slot;
    assign_on_huge_pages(slot, static_cast<std::size_t>(n), -1);
    // A node whose stencil neighbour waits in the front with a smaller key is updated again, to
    // a value no larger, when that neighbour is accepted (it comes first and visits the node),
    // so its push is deferred until then: most nodes are pushed once, not once per support.
    // The neighbour may itself be deferred: it then waits on one with a smaller key still, and
    // that chain ends in the queue, so each link is accepted before the node's key comes up
    // (no flag to read, no branch per neighbour: 17 % faster in 2D, 40 % in 3D).
    auto push_or_defer = [&](std::int64_t x) {
      const double key = -value[x];
      const std::int32_t* sx = &step[T * stencil(x)];
      const unsigned in = inside[x];
      double queued = kInf;  // the smallest key of a neighbour in the queue
      for (int k = 0; k < T; ++k)
        for (int s = -1; s <= 1; s += 2) {
          if (!(in >> bit(k, s) & 1)) continue;
          const std::int64_t y = x + s * sx[k];
          const double vy = value[y];
          queued = std::min(queued, vy < 0 ? -vy : kInf);
        }
      if (queued < key) {
        flags[x] |= kDeferred;
      } else {
        flags[x] &= ~kDeferred;
        heap.push(key, static_cast<std::int32_t>(x));
      }
    };
    // y, just accepted with value vy, is x's neighbour through x's (term, sign) bit b.
    auto visit = [&](std::int64_t x, int b, std::int64_t y, double vy) {
      if (flags[x] & (kComputed | kFrozen) || blocked(x)) return;
      bool lower = false;
      if (hidden.empty() || !(hidden[x] >> b & 1)) {
        std::int32_t at = slot[x];
        if (at < 0) {
          if (free_slots.empty()) {
            at = static_cast<std::int32_t>(pool.size());
            pool.push_back({});
          } else {
            at = free_slots.back();
            free_slots.pop_back();
          }
          slot[x] = at;
          pool[at] = {0, 0, 0, kInf, 0};
          if (track_labels) r.label[x] = r.label[y];  // the smallest support's
        }
        Sums& f = pool[at];
        const int k = b >> 1;
        if (!(f.seen >> k & 1)) {
          f.seen |= 1u << k;
          if (vy < f.u) {
            const double w = rho[T * stencil(x) + k];
            f.a += w, f.b += w * vy, f.g += w * vy * vy;
            f.u = (f.b + std::sqrt(std::max(f.b * f.b - f.a * (f.g - 1), 0.0))) / f.a;
            lower = f.u < -value[x] && f.u <= o.max_distance;
            if (lower) value[x] = -f.u;
          }
        }
      }
      if (lower || flags[x] & kDeferred) push_or_defer(x);
    };
    while (!heap.empty()) {
      const std::int64_t y = heap.pop().second;
      if (flags[y] & kComputed) continue;  // a stale entry
      const double vy = value[y] = -value[y];
      flags[y] |= kComputed;
      ++r.accepted;
      if (slot[y] >= 0) free_slots.push_back(slot[y]), slot[y] = -1;
      if (!is_target.empty() && is_target[y] && --targets_left == 0) break;
      if (!o.constant_metric)  // the per-node lines the front needs next, a few cells ahead
        for (int a = 0; a < dim; ++a)
          for (int sgn = -1; sgn <= 1; sgn += 2) {
            const std::int64_t z = y + sgn * kAhead * stride[a];
            if (z < 0 || z >= n) continue;
            __builtin_prefetch(&rho[T * z]);
            __builtin_prefetch(&step[T * z]);
          }
      if (!(inside[y] & kIrregular)) {  // the nodes reaching y: y's own stencil, reversed
        for (int k = 0; k < T; ++k)
          for (int s = -1; s <= 1; s += 2) {
            const std::int64_t x = neighbour(y, k, s);
            if (x >= 0) visit(x, bit(k, -s), y, vy);
          }
      } else {
        for (std::int32_t i = rev_off[y]; i < rev_off[y + 1]; ++i) visit(rev[i], rev_bit[i], y, vy);
      }
    }
  };
  march(std::integral_constant<int, K>{});
  if (!track_labels && !seeds.empty())
    for (std::int64_t i = 0; i < n; ++i) r.label[i] = flags[i] & kComputed ? seeds.front().label : -1;
  for (std::int64_t i = 0; i < n; ++i)
    if (!(flags[i] & kComputed) || value[i] > o.max_distance) value[i] = kInf, r.label[i] = -1;
  r.distance = std::move(value);
  return r;
}

}  // namespace

AnisotropicGridResult anisotropic_grid_fast_marching(const std::vector<GridSeedPoint>& seeds,
                                                     const AnisotropicGridOptions& options) {
  GEODESIA_REQUIRE(options.dim == 2 || options.dim == 3, "anisotropic marching is 2D or 3D");
  return options.dim == 2 ? march_on_grid<2>(seeds, options) : march_on_grid<3>(seeds, options);
}

}  // namespace geodesia
