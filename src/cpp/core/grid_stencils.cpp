#include "grid_stencils.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>

#include "require.h"
#include "split_range.h"
#include "zeroed_pages.h"

namespace geodesia {
namespace {

constexpr double kInfinity = std::numeric_limits<double>::infinity();

// The tensor checks, without early exits (the boundary's pass over a whole field vectorises).
template <int dim>
bool is_finite(const double* D) {
  bool ok = true;
  for (int i = 0; i < dim * dim; ++i) ok &= std::isfinite(D[i]);
  return ok;
}

// Symmetric to 1e-12 of the diagonal's scale (which bounds every entry of an SPD tensor).
template <int dim>
bool is_symmetric(const double* D) {
  bool ok = true;
  for (int a = 0; a < dim; ++a)
    for (int b = a + 1; b < dim; ++b)
      ok &= std::abs(D[dim * a + b] - D[dim * b + a]) <= 1e-12 * (std::abs(D[0]) + std::abs(D[dim * dim - 1]));
  return ok;
}

// Finite and positive definite: every leading principal minor > 0 (Sylvester).
template <int dim>
bool is_spd(const double* D) {
  if (dim == 2) return is_finite<dim>(D) & (D[0] > 0) & (D[0] * D[3] - D[1] * D[2] > 0);
  const double m2 = D[0] * D[4] - D[1] * D[3];
  const double det = D[0] * (D[4] * D[8] - D[5] * D[7]) - D[1] * (D[3] * D[8] - D[5] * D[6]) +
                     D[2] * (D[3] * D[7] - D[4] * D[6]);
  return is_finite<dim>(D) & (D[0] > 0) & (m2 > 0) & (det > 0);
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
bool reduce_superbase(const double* D, int b[4][3], double f[4][4]) {  // true if b changed
  const int m = dim + 1;
  for (int iter = 0;; ++iter) {
    GEODESIA_REQUIRE(iter < 10000, "Selling's reduction did not converge (metric too anisotropic)");
    pair_forms<dim>(D, b, f);
    int fi = -1, fj = -1;
    for (int i = 0; i < m && fi < 0; ++i)
      for (int j = i + 1; j < m; ++j)
        if (f[i][j] > 0) { fi = i, fj = j; break; }
    if (fi < 0) return iter > 0;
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

// D = Σ ρ_k e_k e_kᵀ from an obtuse superbase b and its pair forms f: the weights (which depend
// on D) and the offsets (which depend on b only).
template <int dim>
void weights(const double f[4][4], double rho[6]) {
  if (dim == 2) {  // ρ_k = −⟨b_i, D b_j⟩ for the other two i, j
    for (int k = 0; k < 3; ++k) {
      const int i = (k + 1) % 3, j = (k + 2) % 3;
      rho[k] = -f[std::min(i, j)][std::max(i, j)];
    }
    return;
  }
  int t = 0;  // ρ_ij = −⟨b_i, D b_j⟩
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j, ++t) rho[t] = -f[i][j];
}
template <int dim>
void offsets(const int b[4][3], int e[6][3]) {
  if (dim == 2) {  // e_k = b_k turned by 90°
    for (int k = 0; k < 3; ++k) e[k][0] = -b[k][1], e[k][1] = b[k][0], e[k][2] = 0;
    return;
  }
  int t = 0;  // e_ij = b_k × b_l ({i, j, k, l} = {0, 1, 2, 3})
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j, ++t) {
      int kl[2], c = 0;
      for (int q = 0; q < 4; ++q)
        if (q != i && q != j) kl[c++] = q;
      const int* u = b[kl[0]];
      const int* v = b[kl[1]];
      e[t][0] = u[1] * v[2] - u[2] * v[1], e[t][1] = u[2] * v[0] - u[0] * v[2], e[t][2] = u[0] * v[1] - u[1] * v[0];
    }
}
template <int dim>
int decompose(const int b[4][3], const double f[4][4], double rho[6], int e[6][3]) {
  weights<dim>(f, rho);
  offsets<dim>(b, e);
  return dim == 2 ? 3 : 6;
}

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

namespace {

template <int dim>
BadTensor first_bad_tensor_of(const double* H, std::int64_t n) {
  constexpr int dd = dim * dim;
  // The common case in one branch-free pass (each thread over half), the ordered search only after.
  bool half_ok[2] = {true, true};
  for_halves(n, kGridParallelNodes, [&](std::int64_t begin, std::int64_t end, int half) {
    bool ok = true;
    for (std::int64_t i = begin; i < end; ++i) ok &= is_symmetric<dim>(H + dd * i) & is_spd<dim>(H + dd * i);
    half_ok[half] = ok;
  });
  if (half_ok[0] && half_ok[1]) return {0, -1};
  for (std::int64_t i = 0; i < n; ++i)
    if (!is_finite<dim>(H + dd * i) || !is_symmetric<dim>(H + dd * i)) return {1, i};
  for (std::int64_t i = 0; i < n; ++i)
    if (!is_spd<dim>(H + dd * i)) return {2, i};
  return {0, -1};
}

}  // namespace

BadTensor first_bad_tensor(const double* H, std::int64_t n, int dim) {
  GEODESIA_REQUIRE(dim == 2 || dim == 3, "tensors are 2×2 or 3×3");
  GEODESIA_REQUIRE(n >= 0, "invalid tensor count");
  return dim == 2 ? first_bad_tensor_of<2>(H, n) : first_bad_tensor_of<3>(H, n);
}

int selling(int dim, const double* D, double rho[6], int e[6][3]) {
  GEODESIA_REQUIRE(dim == 2 || dim == 3, "Selling's decomposition is for 2×2 or 3×3 matrices");
  return dim == 2 ? selling_of<2>(D, rho, e) : selling_of<3>(D, rho, e);
}

namespace {

// Node i's grid coordinates, and the next node's in place (row-major, last axis fastest).
void coordinates_of(std::int64_t i, int dim, const std::int64_t* stride, const std::int64_t* shape, std::int64_t* c) {
  for (int a = 0; a < dim; ++a) c[a] = (i / stride[a]) % shape[a];
}
void advance(int dim, const std::int64_t* shape, std::int64_t* c) {
  for (int a = dim - 1; a >= 0 && ++c[a] == shape[a]; --a) c[a] = 0;
}

// The longest offset coordinate and the longest linear step of some stencils.
struct Reach {
  int offset = 0;
  std::int64_t step = 0;
  void cover(const Reach& r) { offset = std::max(offset, r.offset), step = std::max(step, r.step); }
};

// What a superbase's stencil shares over the nodes whose reduction keeps it: its offsets (also
// as bytes) and how far they reach. Rebuilt only after a flip (smooth metrics: rarely).
template <int dim>
struct StencilShape {
  static constexpr int K = dim == 2 ? 3 : 6;
  bool valid = false;
  int e[6][3];
  std::int8_t e8[K][dim];
  Reach reach;
  void build(const int b[4][3], const std::int64_t* stride) {
    offsets<dim>(b, e);
    reach = Reach();
    for (int k = 0; k < K; ++k) {
      std::int64_t d = 0;
      for (int a = 0; a < dim; ++a) {
        GEODESIA_REQUIRE(std::abs(e[k][a]) < 127, "stencil offsets too long (anisotropy too strong)");
        reach.offset = std::max(reach.offset, std::abs(e[k][a]));
        d += e[k][a] * stride[a];
        e8[k][a] = static_cast<std::int8_t>(e[k][a]);
      }
      reach.step = std::max(reach.step, std::abs(d));
    }
    valid = true;
  }
};

// Stencil i of the metric from the superbase `base` (then stencil i's, the next node's start)
// and its shape: its weights w, stored with the shape's offsets in r.
template <int dim>
void decompose_node(const AnisotropicGridOptions& o, const double* scale, const std::int64_t* stride, std::int64_t i,
                    int base[4][3], StencilShape<dim>& shape, double* w, typename GridStencils<dim>::Record& r) {
  constexpr int K = dim == 2 ? 3 : 6, dd = dim * dim;
  const double* H = o.metric + dd * i;
  GEODESIA_REQUIRE(is_symmetric<dim>(H), "metric at node " << i << " is not symmetric");
  GEODESIA_REQUIRE(is_spd<dim>(H), "metric at node " << i << " is not positive definite");
  double D[9], f[4][4];
  invert<dim>(H, D);
  for (int a = 0; a < dd; ++a) D[a] *= scale[a];
  // D is SPD with H (up to rounding: the reduction is guarded)
  if (reduce_superbase<dim>(D, base, f) || !shape.valid) shape.build(base, stride);
  weights<dim>(f, w);
  for (int k = 0; k < K; ++k) r.rho[k] = w[k];
  std::memcpy(r.e, shape.e8, sizeof shape.e8);  // last: a char store may alias anything read above
}

// The (term, sign) bits of a node at c whose neighbour c ± e_k lies inside the grid with w_k > 0
// (reach: the longest offset coordinate; nodes at least that far from the sides need no tests).
template <int dim>
std::uint16_t inside_bits(const std::int64_t* shape, const std::int64_t* c, const double* w, const int (*e)[3],
                          int reach) {
  constexpr int K = dim == 2 ? 3 : 6;
  bool interior = true;
  for (int a = 0; a < dim; ++a) interior &= (c[a] >= reach) & (c[a] + reach < shape[a]);
  unsigned bits = 0;
  if (interior) {
    for (int k = 0; k < K; ++k) bits |= unsigned(w[k] > 0) * (3u << 2 * k);
    return static_cast<std::uint16_t>(bits);
  }
  for (int k = 0; k < K; ++k)
    for (int s = -1; s <= 1; s += 2) {
      bool in = w[k] > 0;  // & not &&: no branches
      for (int a = 0; a < dim; ++a) in = in & (c[a] + s * e[k][a] >= 0) & (c[a] + s * e[k][a] < shape[a]);
      bits |= unsigned(in) << StencilBits::bit(k, s);
    }
  return static_cast<std::uint16_t>(bits);
}

// Whether two nodes' stencils are the same for the front: offsets in the same order, the same
// zero weights.
template <class Record>
bool same_stencil(const Record& x, const Record& y) {
  bool same = std::memcmp(x.e, y.e, sizeof x.e) == 0;
  for (std::size_t k = 0; k < sizeof x.rho / sizeof x.rho[0]; ++k) same &= (x.rho[k] > 0) == (y.rho[k] > 0);
  return same;
}

// Per stencil (one when the metric is constant) its weights, offsets and steps; per node the
// (term, sign) bits whose neighbour lies inside the grid with a positive weight, so the front
// never divides an index back into coordinates; the longest offset.
// With a varying metric, also the neighbour pairs (x, x + 1_a) whose stencils differ, as x · 4 + a
// (compared as each node is made, while its neighbours' records are still in cache).
template <int dim>
void decompose_nodes(const AnisotropicGridOptions& o, GridStencils<dim>& st, std::vector<std::int64_t>& changes) {
  constexpr int K = dim == 2 ? 3 : 6;
  using Record = typename GridStencils<dim>::Record;
  const std::int64_t n = st.n, n_stencils = o.constant_metric ? 1 : n;
  // Left uninitialised (every field is written below): no zeroing pass, and each thread takes
  // the page faults of its own half.
  st.records.reset(new Record[static_cast<std::size_t>(n_stencils)]);
  Record* const records = st.records.get();
  const std::int64_t stride[3] = {st.stride[0], st.stride[1], st.stride[2]};
  const std::int64_t shape[3] = {o.shape[0], o.shape[1], o.shape[2]};
  double scale[9];  // 1 / (h_a h_b)
  for (int a = 0; a < dim; ++a)
    for (int b = 0; b < dim; ++b) scale[dim * a + b] = 1 / (o.spacing[a] * o.spacing[b]);
  double w[6];
  int e[6][3], base[4][3];
  canonical_superbase<dim>(base);
  if (!o.constant_metric) {
    // Node i's pairs with the nodes before it along each axis, whose partner x lies in [lo, hi).
    auto differing_pairs = [&](std::int64_t i, const std::int64_t* c, std::int64_t lo, std::int64_t hi,
                               std::vector<std::int64_t>& out) {
      for (int a = 0; a < dim; ++a) {
        const std::int64_t x = i - stride[a];
        if (c[a] > 0 && x >= lo && x < hi && !same_stencil(records[x], records[i])) out.push_back(4 * x + a);
      }
    };
    Reach reach[2];  // per half of the nodes
    std::vector<std::int64_t> half_changes[2];
    std::int64_t half_begin[2] = {0, 0}, half_end[2] = {0, 0};
    for_halves(n, kGridParallelNodes, [&](std::int64_t begin, std::int64_t end, int half) {
      double node_w[6];
      int start[4][3];
      StencilShape<dim> current;
      Reach local_reach;  // locals: no false sharing
      std::vector<std::int64_t> local_changes;
      canonical_superbase<dim>(start);
      std::int64_t c[3] = {0, 0, 0};
      coordinates_of(begin, dim, stride, shape, c);
      for (std::int64_t i = begin; i < end; ++i, advance(dim, shape, c)) {
        decompose_node<dim>(o, scale, stride, i, start, current, node_w, records[i]);
        local_reach.cover(current.reach);
        records[i].inside = inside_bits<dim>(shape, c, node_w, current.e, current.reach.offset);
        differing_pairs(i, c, begin, i, local_changes);  // with the other half's nodes: after the join
      }
      reach[half] = local_reach, half_changes[half] = std::move(local_changes);
      half_begin[half] = begin, half_end[half] = end;
    });
    reach[0].cover(reach[1]);
    st.max_offset = reach[0].offset, st.max_step = reach[0].step;
    changes = std::move(half_changes[0]);
    changes.insert(changes.end(), half_changes[1].begin(), half_changes[1].end());
    for (int half = 0; half < 2; ++half) {
      const std::int64_t begin = half_begin[half], last = std::min(half_end[half], begin + stride[0]);
      if (begin == 0) continue;
      std::int64_t c[3] = {0, 0, 0};
      coordinates_of(begin, dim, stride, shape, c);
      for (std::int64_t i = begin; i < last; ++i, advance(dim, shape, c)) differing_pairs(i, c, 0, begin, changes);
    }
    return;
  }
  StencilShape<dim> only;
  decompose_node<dim>(o, scale, stride, 0, base, only, w, records[0]);
  records[0].inside = 0;  // unused: the per-node bits below
  std::memcpy(e, only.e, sizeof e);
  assign_on_huge_pages(st.inside, static_cast<std::size_t>(n), std::uint16_t(0));
  std::uint16_t* const inside = st.inside.data();
  st.max_offset = only.reach.offset, st.max_step = only.reach.step;
  // One stencil: the bits whose offset stays inside, per axis, then per node their AND.
  std::vector<std::uint16_t> along[3];
  for (int a = 0; a < dim; ++a) {
    along[a].resize(static_cast<std::size_t>(shape[a]));
    for (std::int64_t x = 0; x < shape[a]; ++x) {
      unsigned bits = 0;
      for (int k = 0; k < K; ++k)
        for (int s = -1; s <= 1; s += 2)
          bits |= unsigned(w[k] > 0 && x + s * e[k][a] >= 0 && x + s * e[k][a] < shape[a]) << StencilBits::bit(k, s);
      along[a][x] = static_cast<std::uint16_t>(bits);
    }
  }
  std::int64_t c[3] = {0, 0, 0};
  for (std::int64_t i = 0; i < n; ++i, advance(dim, shape, c)) {
    unsigned bits = along[0][c[0]] & along[1][c[1]];
    if (dim == 3) bits &= along[2][c[2]];
    inside[i] = static_cast<std::uint16_t>(bits);
  }
}

// out[y] = OR of in[y + t·stride_b] over t ∈ [−R, R] inside the grid, the +R end without the
// bits of `drop_at_end`.
template <int dim>
void or_filter(const GridStencils<dim>& st, const std::int64_t* shape, const std::vector<std::uint8_t>& in,
               std::vector<std::uint8_t>& out, int b, int R, unsigned drop_at_end) {
  const std::int64_t stride = st.stride[b];
  for_halves(st.n, kGridParallelNodes, [&](std::int64_t begin, std::int64_t end, int) {
    // y's coordinate b, and how far y is into its run of `stride` nodes with that coordinate
    std::int64_t cb = (begin / stride) % shape[b], run = begin % stride;
    for (std::int64_t y = begin; y < end; ++y) {
      unsigned bits = 0;
      const std::int64_t lo = std::max<std::int64_t>(-R, -cb), hi = std::min<std::int64_t>(R, shape[b] - 1 - cb);
      for (std::int64_t t = lo; t <= hi; ++t) bits |= in[y + t * stride] & (t == R ? ~drop_at_end : ~0u);
      out[y] = static_cast<std::uint8_t>(bits);
      if (++run == stride) run = 0, cb = cb + 1 == shape[b] ? 0 : cb + 1;
    }
  });
}

// flags[y] ← OR of flags over the box [y − R, y + R] (one filter per axis, `scratch` of the same
// size); with `pairs`, bit a stands for the pair (x, x + 1_a) and counts only when both ends are
// in the box, so it is left out at the box's +R end along a.
template <int dim>
void spread_over_box(const GridStencils<dim>& st, const std::int64_t* shape, std::vector<std::uint8_t>& flags,
                     std::vector<std::uint8_t>& scratch, int R, bool pairs) {
  for (int b = 0; b < dim; ++b) {
    or_filter(st, shape, flags, scratch, b, R, pairs ? 1u << b : 0u);
    flags.swap(scratch);
  }
}

// Accepting y updates every x that has y among its ± offsets. A constant metric needs no list of
// them (x = y ∓ e_k), nor does a *regular* node: one whose every node within the longest offset
// R shares its stencil (offsets in the same order, the same zero weights), since the nodes
// reaching it are then exactly y ∓ e_k(y). Smooth metrics share their superbase over wide
// regions (the warm-started reduction keeps its order too), so most nodes are regular; the
// others are flagged kIrregular in their inside bits. From `changes`, the differing neighbour
// pairs (x · 4 + a); returns the nodes within R of an irregular one, and lists them in
// `near_list` (increasing) when they were found from boxes.
template <int dim>
std::vector<std::uint8_t> mark_irregular(const AnisotropicGridOptions& o, GridStencils<dim>& st,
                                         const std::vector<std::int64_t>& changes, std::vector<std::int64_t>& near_list) {
  const std::int64_t n = st.n;
  const int R = st.max_offset;
  auto* const records = st.records.get();  // a local: the char stores below would reload members
  std::vector<std::uint8_t> near(static_cast<std::size_t>(n), 0);
  if (R == 0) return near;  // every offset 0: no neighbours at all
  const std::int64_t n_changes = static_cast<std::int64_t>(changes.size());
  // y is irregular when a differing pair lies inside [y − R, y + R]; an x may reach an irregular
  // node when it lies within R of one. Few pairs (smooth metrics): mark those boxes directly;
  // many: two separable OR filters per axis over the whole grid.
  std::int64_t box = 1;
  for (int a = 0; a < dim; ++a) box *= 2 * R + 1;
  if (n_changes * box <= n) {
    std::vector<std::int64_t> irregular;
    auto for_box = [&](const std::int64_t* lo, const std::int64_t* hi, auto&& mark) {
      for (std::int64_t i0 = lo[0]; i0 <= hi[0]; ++i0)
        for (std::int64_t i1 = lo[1]; i1 <= hi[1]; ++i1)
          for (std::int64_t i2 = lo[2]; i2 <= hi[2]; ++i2) mark(i0 * st.stride[0] + i1 * st.stride[1] + i2 * st.stride[2]);
    };
    for (std::int64_t code : changes) {
      const std::int64_t x = code / 4;
      const int along = static_cast<int>(code % 4);
      std::int64_t c[3] = {0, 0, 0}, lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
      coordinates_of(x, dim, st.stride, o.shape, c);
      for (int a = 0; a < dim; ++a) {  // the ys within R of both x and x + 1_along
        lo[a] = std::max<std::int64_t>(0, c[a] + (a == along) - R);
        hi[a] = std::min<std::int64_t>(o.shape[a] - 1, c[a] + R);
      }
      for_box(lo, hi, [&](std::int64_t y) {
        if (records[y].inside & StencilBits::kIrregular) return;
        records[y].inside |= StencilBits::kIrregular;
        irregular.push_back(y);
      });
    }
    st.irregular = static_cast<std::int64_t>(irregular.size());
    for (std::int64_t y : irregular) {
      std::int64_t c[3] = {0, 0, 0}, lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
      coordinates_of(y, dim, st.stride, o.shape, c);
      for (int a = 0; a < dim; ++a)
        lo[a] = std::max<std::int64_t>(0, c[a] - R), hi[a] = std::min<std::int64_t>(o.shape[a] - 1, c[a] + R);
      for_box(lo, hi, [&](std::int64_t x) {
        if (!near[x]) near[x] = 1, near_list.push_back(x);
      });
    }
    std::sort(near_list.begin(), near_list.end());
    return near;
  }
  // Bit a of change[x]: x and x + 1_a differ; spread over the pairs inside [y − R, y + R], it
  // flags the irregular nodes, and spread again, the nodes within R of one.
  std::vector<std::uint8_t>& change = near;
  std::vector<std::uint8_t> spread(static_cast<std::size_t>(n));
  for (std::int64_t code : changes) change[code / 4] |= std::uint8_t(1u << (code % 4));
  spread_over_box(st, o.shape, change, spread, R, true);
  for (std::int64_t y = 0; y < n; ++y) {
    const bool irregular = change[y] != 0;
    if (irregular) records[y].inside |= StencilBits::kIrregular, ++st.irregular;
    change[y] = irregular;
  }
  spread_over_box(st, o.shape, change, spread, R, false);  // the xs that may reach an irregular node
  return change;
}

// The irregular nodes' reverse lists, from the nodes `near` them: counted, then filled. From
// `near_list` (the near nodes in increasing order) when it was made, else by scanning `near`,
// each half of the ys on its own thread (the xs reaching a half lie within the longest step of
// it); the lists come out the same either way.
template <int dim>
void reverse_lists(GridStencils<dim>& st, const std::vector<std::uint8_t>& near,
                   const std::vector<std::int64_t>& near_list) {
  constexpr int K = dim == 2 ? 3 : 6;
  const std::int64_t n = st.n;
  const std::int64_t reach = st.max_step;
  assign_on_huge_pages(st.rev_off, static_cast<std::size_t>(n) + 1, 0);
  std::vector<std::int32_t> cur;  // the next free entry of each y's list
  for (int pass = 0; pass < 2; ++pass) {
    if (pass == 1) {
      for (std::int64_t i = 0; i < n; ++i) st.rev_off[i + 1] += st.rev_off[i];
      assign_on_huge_pages(st.rev, static_cast<std::size_t>(st.rev_off[n]), 0);
      assign_on_huge_pages(st.rev_bit, static_cast<std::size_t>(st.rev_off[n]), std::uint8_t(0));
      cur.assign(st.rev_off.begin(), st.rev_off.end() - 1);
    }
    // The irregular ys in [begin, end) that near node i reaches: counted or listed.
    auto reach_from = [&](std::int64_t i, std::int64_t begin, std::int64_t end) {
      for (int k = 0; k < K; ++k)
        for (int s = -1; s <= 1; s += 2) {
          const std::int64_t j = st.neighbour(i, k, s);
          if (j < begin || j >= end || !(st.inside_bits(j) & StencilBits::kIrregular)) continue;  // also j = -1
          if (pass == 0) {
            ++st.rev_off[j + 1];
          } else {
            st.rev_bit[cur[j]] = static_cast<std::uint8_t>(StencilBits::bit(k, s));
            st.rev[cur[j]++] = static_cast<std::int32_t>(i);
          }
        }
    };
    if (!near_list.empty()) {
      for (std::int64_t i : near_list) reach_from(i, 0, n);
      continue;
    }
    for_halves(n, kGridParallelNodes, [&](std::int64_t begin, std::int64_t end, int) {
      const std::int64_t first = std::max<std::int64_t>(0, begin - reach), last = std::min(n, end + reach);
      for (std::int64_t i = first; i < last; ++i)
        if (near[i]) reach_from(i, begin, end);
    });
  }
}

}  // namespace

RingStencils2D::RingStencils2D(const AnisotropicGridOptions& o, const std::int64_t lo[2], const std::int64_t hi[2])
    : o_(o) {
  GEODESIA_REQUIRE(o.dim == 2 && !o.constant_metric && o.metric != nullptr, "ring stencils are for varying 2D metrics");
  for (int a = 0; a < 2; ++a) {
    GEODESIA_REQUIRE(o.shape[a] >= 1 && o.shape[a] < (std::int64_t(1) << 31), "grid shape is invalid");
    GEODESIA_REQUIRE(o.spacing[a] > 0 && std::isfinite(o.spacing[a]), "grid spacing must be > 0");
    lo_[a] = std::min(std::max<std::int64_t>(lo[a], 0), o.shape[a] - 1);
    hi_[a] = std::min(std::max(hi[a], lo_[a]), o.shape[a] - 1);
    rings_ = std::max(rings_, 1 + std::max(lo_[a], o.shape[a] - 1 - hi_[a]));
  }
  st_.n = o.shape[0] * o.shape[1];
  GEODESIA_REQUIRE(st_.n < (std::int64_t(1) << 31), "grid shape is invalid");
  st_.stride[0] = stride0_ = o.shape[1];
  // The largest condition number of S H S (that of the rescaled dual metric D̃), from its
  // trace and determinant; inf for a tensor that is not positive definite (the stencils throw
  // there, naming it).
  const double h00 = o.spacing[0] * o.spacing[0], h01 = o.spacing[0] * o.spacing[1], h11 = o.spacing[1] * o.spacing[1];
  double worst[2] = {1, 1};
  for_halves(st_.n, kGridParallelNodes, [&](std::int64_t begin, std::int64_t end, int half) {
    double w = 1;
    for (std::int64_t i = begin; i < end; ++i) {
      const double* H = o.metric + 4 * i;
      const double m00 = h00 * H[0], m01 = h01 * H[1], m11 = h11 * H[3];
      const double t = 0.5 * (m00 + m11), det = m00 * m11 - m01 * m01;
      const double top = t + std::sqrt(std::max(t * t - det, 0.0));
      const double kappa = det > 0 && top < kInfinity ? top * top / det : kInfinity;
      w = std::max(w, kappa);
    }
    worst[half] = w;
  });
  const double bound = std::sqrt(2 * std::max(worst[0], worst[1])) * (1 + 1e-9);
  bound_ = bound < kMaxBound + 1 ? std::max(1, static_cast<int>(bound)) : kMaxBound + 1;
  if (o.ring_offset_bound > 0) bound_ = std::min(o.ring_offset_bound, kMaxBound);
  if (!worthwhile()) return;
  st_.records.reset(new Record[static_cast<std::size_t>(st_.n)]);  // written by build(), ring by ring
  irregular_.reset(new std::uint8_t[static_cast<std::size_t>(st_.n)]());
}

namespace {
struct OffsetOverflow {};  // an offset past the bound: the front may have read a node too early
}  // namespace

void RingStencils2D::build() noexcept {
  try {
    build_rings();
  } catch (const OffsetOverflow&) {
    overflow_ = true;  // the caller starts over without rings
    done_.store(-1, std::memory_order_release);
  } catch (...) {
    error_ = std::current_exception();
    done_.store(-1, std::memory_order_release);
  }
}

void RingStencils2D::build_rings() {
  constexpr std::int64_t kChunkNodes = 2048;  // rings are published a group of this size at a time
  const std::int64_t shape[3] = {o_.shape[0], o_.shape[1], 1}, stride[3] = {stride0_, 1, 1};
  double scale[4];
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b) scale[2 * a + b] = 1 / (o_.spacing[a] * o_.spacing[b]);
  Record* const rec = st_.records.get();
  std::uint8_t* const irregular = irregular_.get();
  auto box = [&](std::int64_t r, std::int64_t* blo, std::int64_t* bhi) {
    for (int a = 0; a < 2; ++a) blo[a] = std::max<std::int64_t>(0, lo_[a] - r), bhi[a] = std::min(shape[a] - 1, hi_[a] + r);
  };
  auto area = [&](std::int64_t r) -> std::int64_t {  // of rings [0, r]
    if (r < 0) return 0;
    std::int64_t blo[2], bhi[2];
    box(r, blo, bhi);
    return (bhi[0] - blo[0] + 1) * (bhi[1] - blo[1] + 1);
  };
  auto longest_offset = [](const Record& x) {
    int m = 0;
    for (const auto& e : x.e) m = std::max(m, std::max(std::abs(int(e[0])), std::abs(int(e[1]))));
    return m;
  };
  // A differing pair (x, x + 1_along): every y within the longer of the two ends' offsets of
  // both is irregular. (Enough: a node z reaching y from |z − y| ≤ offset(z) with another
  // stencil than y's has, on a lattice path from y to z, a last differing pair whose far end
  // shares z's stencil and offsets; the first differing pair from y likewise covers the nodes
  // y's own stencil points to.)
  // The irregular bit goes into made records at once (the front reads nothing within one bound
  // of the newest ring: lag() is two), and into the others as they are made.
  std::int64_t r0 = 0, r1 = 0, newest = -1;  // the rings being made; the last node made
  auto made = [&](std::int64_t z) { return ring(z) < r0 || (ring(z) < r1 && z <= newest); };
  auto mark = [&](std::int64_t x, std::int64_t row, std::int64_t col, int along) {
    const std::int64_t next = x + stride[along];
    if (same_stencil(rec[x], rec[next])) return;
    const int r = std::max(longest_offset(rec[x]), longest_offset(rec[next]));
    const std::int64_t c[2] = {row, col};
    std::int64_t blo[2], bhi[2];
    for (int a = 0; a < 2; ++a)
      blo[a] = std::max<std::int64_t>(0, c[a] + (a == along) - r), bhi[a] = std::min(shape[a] - 1, c[a] + r);
    for (std::int64_t i0 = blo[0]; i0 <= bhi[0]; ++i0)
      for (std::int64_t i1 = blo[1]; i1 <= bhi[1]; ++i1) {
        const std::int64_t z = i0 * stride0_ + i1;
        if (irregular[z]) continue;
        irregular[z] = 1;
        if (made(z)) rec[z].inside |= StencilBits::kIrregular;
      }
  };
  double w[6];
  int start[4][3];
  canonical_superbase<2>(start);
  StencilShape<2> current;
  int seen = 0;
  for (r0 = 0; r0 < rings_;) {
    r1 = r0 + 1;
    while (r1 < rings_ && area(r1 - 1) - area(r0 - 1) < kChunkNodes) ++r1;
    std::int64_t olo[2], ohi[2], ilo[2] = {0, 0}, ihi[2] = {-1, -1};
    box(r1 - 1, olo, ohi);
    if (r0 > 0) box(r0 - 1, ilo, ihi);
    auto in_inner = [&](std::int64_t row, std::int64_t col) {
      return row >= ilo[0] && row <= ihi[0] && col >= ilo[1] && col <= ihi[1];
    };
    // Rings [r0, r1): the outer box less the inner one, row by row. A node's pairs with the
    // nodes before it in the outer box, and after it in the inner one (both already made).
    auto make = [&](std::int64_t row, std::int64_t col) {
      const std::int64_t i = row * stride0_ + col, c[3] = {row, col, 0};
      decompose_node<2>(o_, scale, stride, i, start, current, w, rec[i]);
      rec[i].inside = inside_bits<2>(shape, c, w, current.e, current.reach.offset) |
                      (irregular[i] ? StencilBits::kIrregular : 0);
      newest = i;
      if (current.reach.offset > bound_) throw OffsetOverflow();
      seen = std::max(seen, current.reach.offset);
      if (col > olo[1]) mark(i - 1, row, col - 1, 1);
      if (row > olo[0]) mark(i - stride0_, row - 1, col, 0);
      if (in_inner(row, col + 1)) mark(i, row, col, 1);
      if (in_inner(row + 1, col)) mark(i, row, col, 0);
    };
    for (std::int64_t row = olo[0]; row <= ohi[0]; ++row) {
      if (row >= ilo[0] && row <= ihi[0]) {
        for (std::int64_t col = olo[1]; col < ilo[1]; ++col) make(row, col);
        for (std::int64_t col = ihi[1] + 1; col <= ohi[1]; ++col) make(row, col);
      } else {
        for (std::int64_t col = olo[1]; col <= ohi[1]; ++col) make(row, col);
      }
    }
    offset_so_far_.store(seen, std::memory_order_relaxed);
    done_.store(r1, std::memory_order_release);
    if (stop_.load(std::memory_order_relaxed)) break;
    r0 = r1;
  }
  st_.max_offset = seen;
}

template <int dim>
GridStencils<dim> grid_stencils(const AnisotropicGridOptions& o) {
  GEODESIA_REQUIRE(o.dim == dim, "the stencils' dimension differs from the options'");
  GridStencils<dim> st;
  st.constant = o.constant_metric;
  st.n = 1;
  for (int a = 0; a < dim; ++a) {
    GEODESIA_REQUIRE(o.shape[a] >= 1 && o.shape[a] < (std::int64_t(1) << 31), "grid shape is invalid");
    GEODESIA_REQUIRE(o.spacing[a] > 0 && std::isfinite(o.spacing[a]), "grid spacing must be > 0");
    st.n *= o.shape[a];
    GEODESIA_REQUIRE(st.n < (std::int64_t(1) << 31), "grid shape is invalid");
  }
  GEODESIA_REQUIRE(o.metric != nullptr, "a metric is required");
  for (int a = dim - 2; a >= 0; --a) st.stride[a] = st.stride[a + 1] * o.shape[a + 1];
  std::vector<std::int64_t> changes;
  decompose_nodes<dim>(o, st, changes);
  if (!o.constant_metric) {
    std::vector<std::int64_t> near_list;
    const std::vector<std::uint8_t> near = mark_irregular<dim>(o, st, changes, near_list);
    if (st.irregular > 0) reverse_lists<dim>(st, near, near_list);
  }
  return st;
}

template GridStencils<2> grid_stencils<2>(const AnisotropicGridOptions&);
template GridStencils<3> grid_stencils<3>(const AnisotropicGridOptions&);

}  // namespace geodesia
