#include "grid_anisotropic.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <memory>
#include <system_error>
#include <thread>

#include "always_inline.h"
#include "grid_stencils.h"
#include "radix_heap.h"
#include "require.h"
#include "split_range.h"
#include "zeroed_pages.h"

namespace geodesia {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// 3D: the front's copy of a node's stencil with its offsets as linear steps — 16-bit when every
// step fits, so 64 bytes, one line (the set-up's records hold offsets: 72 bytes, two lines; they
// marched 1.18× slower in a crossover A/B). 2D reads the set-up's 32-byte records directly.
template <int K, class Step>
struct alignas(8) SteppedRecord {
  double rho[K];
  Step step[K];
  std::uint16_t inside;
};
template <int dim, int K, class Step>
std::int64_t record_step(const SteppedRecord<K, Step>& r, int k, std::int64_t, std::int64_t) {
  return r.step[k];
}
template <int dim>  // the set-up's own records: from the offsets
std::int64_t record_step(const typename GridStencils<dim>::Record& r, int k, std::int64_t s0, std::int64_t s1) {
  return GridStencils<dim>::linear_step(r.e[k], s0, s1);
}

// With `rings` (2D, a varying metric), the stencils are still being built on another thread:
// a node is accepted only once its ring is final, and an irregular node's reachers are found
// by scanning the nodes within the longest offset (the rings keep no reverse lists).
template <int dim, class Record, bool Rings = false>
AnisotropicGridResult march_on_grid(const GridStencils<dim>& st, const Record* node,
                                    const std::vector<GridSeedPoint>& seeds, const AnisotropicGridOptions& o,
                                    const RingStencils2D* rings = nullptr) {
  const std::int64_t n = st.n;
  const std::int64_t* stride = st.stride;
  constexpr int K = dim == 2 ? 3 : 6;
  constexpr std::uint16_t kIrregular = StencilBits::kIrregular;
  const int dd = dim * dim;
  auto tensor = [&](std::int64_t i) { return o.metric + (o.constant_metric ? 0 : dd * i); };
  // The front's own copies of GridStencils' accessors: raw pointers, local strides, a
  // compile-time K and `bit` as a lambda in the hot loops (a function pointer there was an
  // indirect call per neighbour: 40 % slower). A constant metric keeps one record, its steps
  // and per-node inside bits apart.
  const bool constant = o.constant_metric;
  const std::uint16_t* inside = st.inside.data();
  const std::int32_t *rev_off = st.rev_off.data(), *rev = st.rev.data();
  const std::uint8_t* rev_bit = st.rev_bit.data();
  const std::int64_t s0 = st.stride[0], s1 = st.stride[1];
  std::int64_t constant_step[K];
  for (int k = 0; k < K; ++k) constant_step[k] = constant ? st.step(0, k) : 0;
  auto bit = [](int k, int sign) { return StencilBits::bit(k, sign); };
  auto record = [&](std::int64_t x) -> const Record& { return node[constant ? 0 : x]; };
  auto inside_bits = [&](std::int64_t x) -> unsigned { return constant ? inside[x] : node[x].inside; };
  // e_k as a linear step (in 2D from the record's offsets, a multiply-add a neighbour: cheaper
  // than the bytes a node it would take to store them).
  auto step_of = [&](const Record& rx, int k) -> std::int64_t {
    return constant ? constant_step[k] : record_step<dim>(rx, k, s0, s1);
  };
  auto neighbour = [&](std::int64_t x, int k, int sign) -> std::int64_t {
    if (!(inside_bits(x) >> bit(k, sign) & 1)) return -1;
    return x + sign * step_of(record(x), k);
  };
  auto blocked = [&](std::int64_t i) { return o.mask && o.mask[i]; };
  AnisotropicGridResult r;
  r.max_offset = Rings ? 0 : st.max_offset;  // rings: still growing (the caller sets it after)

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
          const std::int8_t* e = st.record(x).e[k];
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
  // Per node its state, in one int32 the front reads anyway: far, accepted, a frozen seed value,
  // or (≥ 0) its slot in the front's pool of sums (a separate flags array cost a load a visit).
  constexpr std::int32_t kFar = -1, kAccepted = -2, kFrozen = -3;
  std::vector<std::int32_t> slot;
  assign_on_huge_pages(slot, static_cast<std::size_t>(n), kFar);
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
            value[q] = -u, r.label[q] = s.label, slot[q] = kFrozen;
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
    std::uint32_t seen;  // the terms that have had a support, and kDeferred (see push_or_defer)
  };
  constexpr std::uint32_t kDeferred = 1u << 31;
  // The front in a function of its own (a lambda): compiled inline with the set-up above, it
  // ran 5–7 % slower.
  auto march = [&] {
    constexpr int T = K, kAhead = 3;
    std::vector<Sums> pool;  // the front's sums, a slot per node from its first support to acceptance
    std::vector<std::int32_t> free_slots;
    // A node whose stencil neighbour waits in the front with a smaller key is updated again, to
    // a value no larger, when that neighbour is accepted (it comes first and visits the node),
    // so its push is deferred until then: most nodes are pushed once, not once per support.
    // The neighbour may itself be deferred: it then waits on one with a smaller key still, and
    // that chain ends in the queue, so each link is accepted before the node's key comes up
    // (no flag to read, no branch per neighbour: 17 % faster in 2D, 40 % in 3D). Only the
    // neighbours through terms without a support can lower the node: a term's second support
    // changes nothing, so waiting for it would only delay the push (a node with every term
    // supported is final and pushed at once).
    auto push_or_defer = [&](std::int64_t x, Sums& f) {
      const double key = -value[x];
      const Record& rx = record(x);
      const unsigned in = inside_bits(x);
      double queued = kInf;  // the smallest key of a neighbour in the queue
      for (int k = 0; k < T; ++k)
        for (int s = -1; s <= 1; s += 2) {
          if (f.seen >> k & 1) continue;
          if (!(in >> bit(k, s) & 1)) continue;
          const std::int64_t y = x + s * step_of(rx, k);
          const double vy = value[y];
          queued = std::min(queued, vy < 0 ? -vy : kInf);
        }
      if (queued < key) {
        f.seen |= kDeferred;
      } else {
        f.seen &= ~kDeferred;
        heap.push(key, static_cast<std::int32_t>(x));
      }
    };
    // y, just accepted with value vy, is x's neighbour through x's (term, sign) bit b.
    auto visit = [&](std::int64_t x, int b, std::int64_t y, double vy) GEODESIA_ALWAYS_INLINE {
      std::int32_t at = slot[x];
      if (at == kAccepted || at == kFrozen || blocked(x)) return;
      bool lower = false;
      if (hidden.empty() || !(hidden[x] >> b & 1)) {
        if (at == kFar) {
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
            const double w = record(x).rho[k];
            f.a += w, f.b += w * vy, f.g += w * vy * vy;
            // 1/a beside the square root, not after it: the two long latencies overlap.
            const double inverse_a = 1 / f.a;
            f.u = (f.b + std::sqrt(std::max(f.b * f.b - f.a * (f.g - 1), 0.0))) * inverse_a;
            lower = f.u < -value[x] && f.u <= o.max_distance;
            if (lower) value[x] = -f.u;
          }
        }
      }
      if (at >= 0 && (lower || pool[at].seen & kDeferred)) push_or_defer(x, pool[at]);
    };
    // Rings: [0, known_done) are final; scan, the longest offset in them.
    std::int64_t known_done = 0;
    int scan = 0;
    // An irregular node's reachers: at most one per (node, term, sign) around it.
    const std::size_t most = Rings ? std::size_t(2 * K) * (2 * RingStencils2D::kMaxBound + 1) * (2 * RingStencils2D::kMaxBound + 1) : 0;
    std::vector<std::int32_t> found_list(most);
    std::vector<std::uint8_t> found_bit_list(most);
    std::int32_t* const found = found_list.data();
    std::uint8_t* const found_bit = found_bit_list.data();
    bool all_ready = !Rings;
    // Whether y may be accepted now, after waiting for its rings if need be (false: they failed).
    auto wait_for_rings = [&](std::int64_t y) GEODESIA_NEVER_INLINE {
      const std::int64_t need = rings->ring(y) + rings->lag();
      if (need < known_done) return true;
      std::int64_t done;
      while ((done = rings->rings_done()) >= 0 && done <= need && done < rings->ring_count()) std::this_thread::yield();
      if (done < 0) return false;
      known_done = done, scan = rings->offset_so_far(), all_ready = done == rings->ring_count();
      return true;
    };
    while (!heap.empty()) {
      const std::int64_t y = heap.pop().second;
      if (slot[y] == kAccepted) continue;  // a stale entry
      if constexpr (Rings) {
        if (!all_ready && !wait_for_rings(y)) break;  // the stencils failed: the caller rethrows or starts over
      }
      const double vy = value[y] = -value[y];
      if (slot[y] >= 0) free_slots.push_back(slot[y]);
      slot[y] = kAccepted;
      ++r.accepted;
      if (!is_target.empty() && is_target[y] && --targets_left == 0) break;
      // What the front reads next, a few cells ahead: the stencil records (varying metrics), the
      // values and the states (their lines too: ~3 % at 512², single-build runs alternating).
      for (int a = 0; a < dim; ++a)
        for (int sgn = -1; sgn <= 1; sgn += 2) {
          const std::int64_t z = y + sgn * kAhead * stride[a];
          if (z < 0 || z >= n) continue;
          if (!constant) __builtin_prefetch(&node[z]);
          __builtin_prefetch(&value[z]);
          __builtin_prefetch(&slot[z]);
        }
      if (!(inside_bits(y) & kIrregular)) {  // the nodes reaching y: y's own stencil, reversed
        for (int k = 0; k < T; ++k)
          for (int s = -1; s <= 1; s += 2) {
            const std::int64_t x = neighbour(y, k, s);
            if (x >= 0) visit(x, bit(k, -s), y, vy);
          }
      } else {
        const std::int32_t* from = rev + (Rings ? 0 : rev_off[y]);
        const std::uint8_t* from_bit = rev_bit + (Rings ? 0 : rev_off[y]);
        std::int64_t count = Rings ? 0 : rev_off[y + 1] - rev_off[y];
        if constexpr (Rings) {  // y's reachers from the nodes around it, in increasing order as the lists
          from = found, from_bit = found_bit;
          const std::int64_t row = y / s0, col = y - row * s0;
          for (std::int64_t i0 = std::max<std::int64_t>(0, row - scan); i0 <= std::min(o.shape[0] - 1, row + scan); ++i0)
            for (std::int64_t i1 = std::max<std::int64_t>(0, col - scan); i1 <= std::min(o.shape[1] - 1, col + scan); ++i1) {
              const std::int64_t x = i0 * s0 + i1;
              const Record& rx = record(x);
              const unsigned in = inside_bits(x);
              for (int k = 0; k < T; ++k)
                for (int s = -1; s <= 1; s += 2)
                  if ((in >> bit(k, s) & 1) && x + s * step_of(rx, k) == y) {
                    found[count] = static_cast<std::int32_t>(x);
                    found_bit[count++] = static_cast<std::uint8_t>(bit(k, s));
                  }
            }
        }
        for (std::int64_t i = 0; i < count; ++i) visit(from[i], from_bit[i], y, vy);
      }
    }
  };
  march();
  // Unreached (or beyond max_distance): inf and no label; one label: filled here (two threads).
  const std::int32_t only_label = seeds.empty() ? -1 : seeds.front().label;
  for_halves(n, kGridParallelNodes, [&](std::int64_t begin, std::int64_t end, int) {
    for (std::int64_t i = begin; i < end; ++i) {
      const bool reached = slot[i] == kAccepted && value[i] <= o.max_distance;
      if (!track_labels) r.label[i] = reached ? only_label : -1;
      if (!reached) value[i] = kInf, r.label[i] = -1;
    }
  });
  r.distance = std::move(value);
  return r;
}

}  // namespace

namespace {

template <class Step>
AnisotropicGridResult march_stepped_3d(const GridStencils<3>& st, const std::vector<GridSeedPoint>& seeds,
                                       const AnisotropicGridOptions& o) {
  constexpr int K = GridStencils<3>::K;
  const std::int64_t n_records = st.constant ? 1 : st.n;
  // Left uninitialised (no zeroing pass) and filled on two threads, which also take its page faults.
  std::unique_ptr<SteppedRecord<K, Step>[]> copy(new SteppedRecord<K, Step>[static_cast<std::size_t>(n_records)]);
  for_halves(n_records, kGridParallelNodes, [&](std::int64_t begin, std::int64_t end, int) {
    for (std::int64_t i = begin; i < end; ++i) {
      const auto& r = st.records[i];
      for (int k = 0; k < K; ++k) copy[i].rho[k] = r.rho[k], copy[i].step[k] = static_cast<Step>(st.step(i, k));
      copy[i].inside = r.inside;
    }
  });
  return march_on_grid<3>(st, copy.get(), seeds, o);
}

// The stencils built ring by ring around the seeds on a second thread while the front marches
// (the set-up's ~15 % of the time hidden), where that pays: a large grid with a varying metric,
// no mask (its blocked segments are found before the march), seeds in a small box, two cores.
// Otherwise (or after an offset the rings' bound missed, never seen) the whole set-up first.
bool march_2d_in_rings(const std::vector<GridSeedPoint>& seeds, const AnisotropicGridOptions& o,
                       AnisotropicGridResult& out) {
  if (!o.rings || o.constant_metric || o.mask || seeds.empty() || o.shape[0] * o.shape[1] < kGridParallelNodes ||
      std::thread::hardware_concurrency() < 2)
    return false;
  std::int64_t lo[2], hi[2];
  for (int a = 0; a < 2; ++a) {
    double low = seeds[0].position[a], high = low;
    for (const GridSeedPoint& s : seeds) low = std::min(low, s.position[a]), high = std::max(high, s.position[a]);
    if (!(low >= -0.5 && high <= o.shape[a] - 0.5)) return false;  // the march names the bad seed
    lo[a] = static_cast<std::int64_t>(std::floor(low)), hi[a] = static_cast<std::int64_t>(std::ceil(high));
  }
  if ((hi[0] - lo[0] + 1) * (hi[1] - lo[1] + 1) * 16 > o.shape[0] * o.shape[1]) return false;
  RingStencils2D rings(o, lo, hi);
  if (!rings.worthwhile()) return false;
  std::thread helper;
  try {
    helper = std::thread([&rings] { rings.build(); });
  } catch (const std::system_error&) {
    return false;
  }
  try {
    out = march_on_grid<2, GridStencils<2>::Record, true>(rings.stencils(), rings.records(), seeds, o, &rings);
  } catch (...) {
    rings.stop();
    helper.join();
    throw;
  }
  rings.stop();
  helper.join();
  rings.rethrow_if_failed();
  out.max_offset = rings.stencils().max_offset;
  out.in_rings = true;
  return !rings.overflowed();
}

AnisotropicGridResult march_2d(const std::vector<GridSeedPoint>& seeds, const AnisotropicGridOptions& o) {
  AnisotropicGridResult r;
  if (march_2d_in_rings(seeds, o, r)) return r;
  const GridStencils<2> st = grid_stencils<2>(o);
  return march_on_grid<2>(st, st.records.get(), seeds, o);
}

AnisotropicGridResult march_3d(const std::vector<GridSeedPoint>& seeds, const AnisotropicGridOptions& o) {
  const GridStencils<3> st = grid_stencils<3>(o);
  return st.max_step <= std::numeric_limits<std::int16_t>::max() ? march_stepped_3d<std::int16_t>(st, seeds, o)
                                                                 : march_stepped_3d<std::int32_t>(st, seeds, o);
}

}  // namespace

AnisotropicGridResult anisotropic_grid_fast_marching(const std::vector<GridSeedPoint>& seeds,
                                                     const AnisotropicGridOptions& options) {
  GEODESIA_REQUIRE(options.dim == 2 || options.dim == 3, "anisotropic marching is 2D or 3D");
  return options.dim == 2 ? march_2d(seeds, options) : march_3d(seeds, options);
}

}  // namespace geodesia
