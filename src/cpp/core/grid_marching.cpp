#include "grid_marching.h"

#include <algorithm>
#include <cmath>

#include "radix_heap.h"
#include "require.h"

namespace geodesia {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Solve Σ c_k (u − w_k)² = W² over the causal subset (Rouy–Tourin): supports in increasing
// order, each added while the solution exceeds it. w[k] = inf: no support on axis k; w must
// hold at least one finite value. r[k] = 1 / √c[k] gives the one-support solution without a root.
template <int D>
inline double causal_solve(double* w, double* c, double* r, double W) {
  for (int a = 1; a < D; ++a)  // sort by w
    for (int b = a; b > 0 && w[b] < w[b - 1]; --b)
      std::swap(w[b], w[b - 1]), std::swap(c[b], c[b - 1]), std::swap(r[b], r[b - 1]);
  double u = w[0] + W * r[0];
  double a = c[0], b = c[0] * w[0], g = b * w[0];
  for (int m = 1; m < D && u > w[m]; ++m) {
    a += c[m], b += c[m] * w[m], g += c[m] * w[m] * w[m];
    const double disc = b * b - a * (g - W * W);
    u = (b + std::sqrt(std::max(disc, 0.0))) / a;  // Δ < 0 only by round-off
  }
  return u;
}

// One front on a D-dimensional grid. One double per node holds the accepted value (≥ 0) or the
// negated tentative one (−inf: far), so an update reads its neighbours' values without testing
// their state, from half the memory of two arrays; nodes at least two cells from every face
// (almost all of them) are updated without bounds checks.
template <int D>
class Marcher {
 public:
  Marcher(const std::vector<GridSeed>& seeds, const GridOptions& o, std::int64_t n)
      : seeds_(seeds), o_(o), n_(n), value_(n, -kInf), flags_(n, 0) {
    for (int k = D - 1; k >= 0; --k) stride_[k] = k == D - 1 ? 1 : stride_[k + 1] * o.shape[k + 1];
    for (int k = 0; k < D; ++k) h_[k] = o.spacing[k], c_[k] = 1 / (h_[k] * h_[k]);
    for (int subset = 1; subset < (1 << D); ++subset) {
      double a = 0;
      for (int k = 0; k < D; ++k)
        if (subset >> k & 1) a += c_[k];
      inverse_sum_[subset] = 1 / a;
    }
    // Labels are only worth their reads and writes with several seeds (factoring needs them).
    track_labels_ = seeds.size() > 1 || o.factored;
    if (track_labels_) label_.assign(n, -1);
    if (o.mask)
      for (std::int64_t i = 0; i < n; ++i) flags_[i] = o.mask[i] ? kBlocked : 0;
  }

  GridResult run() {
    prepare_heuristic();
    place_seeds();
    prepare_targets();
    while (!heap_.empty()) {
      const std::int64_t i = heap_.pop().second;
      if (flags_[i] & kComputed) continue;  // a stale entry: the node was accepted through a smaller key
      std::int64_t x[3] = {0, 0, 0};
      coords(i, x);
      const bool interior = is_interior(x);
      double u = tentative(i);
      if (o_.order == 2 && !(flags_[i] & kFrozen)) u = interior ? second_order<true>(i, x, u) : second_order<false>(i, x, u);
      value_[i] = u;
      flags_[i] |= kComputed;
      ++result_.accepted;
      if (!is_target_.empty() && is_target_[i] && --targets_left_ == 0) break;
      interior ? relax_neighbours<true>(i, x) : relax_neighbours<false>(i, x);
    }
    return finish();
  }

 private:
  // Per node: accepted, an exact seed value (never updated), an obstacle, a push deferred (the
  // node holds a tentative value but no queue entry with it; see has_earlier_neighbour).
  static constexpr std::uint8_t kComputed = 1, kFrozen = 2, kBlocked = 4, kDeferred = 8;

  double W(std::int64_t i) const { return o_.cost ? o_.cost[i] : 1.0; }
  // The accepted value of node j, inf before. A tentative −0.0 (a seed exactly on a node) reads
  // as 0: it is frozen, so that is already its final value.
  double accepted(std::int64_t j) const {
    const double v = value_[j];
    return v >= 0 ? v : kInf;
  }
  double tentative(std::int64_t j) const { return -value_[j]; }

  // Grid coordinates of node i: D − 1 32-bit divisions (n < 2³¹), once per accepted node.
  void coords(std::int64_t i, std::int64_t* x) const {
    std::uint32_t rest = static_cast<std::uint32_t>(i);
    for (int k = 0; k + 1 < D; ++k) {
      const std::uint32_t q = rest / static_cast<std::uint32_t>(stride_[k]);
      x[k] = q;
      rest -= q * static_cast<std::uint32_t>(stride_[k]);
    }
    x[D - 1] = rest;
  }
  bool is_interior(const std::int64_t* x) const {
    for (int k = 0; k < D; ++k)
      if (x[k] < 2 || x[k] >= o_.shape[k] - 2) return false;
    return true;
  }
  bool inside(std::int64_t y, int k) const { return y >= 0 && y < o_.shape[k]; }

  // The accepted value of node j's neighbour at `side` along axis k (inf off the grid).
  template <bool Interior>
  double neighbour(std::int64_t j, const std::int64_t* x, int k, int side) const {
    if (!Interior && !inside(x[k] + side, k)) return kInf;
    return accepted(j + side * stride_[k]);
  }

  // First-order value of node j (coordinates x) from its accepted neighbours (Rouy–Tourin: the
  // smaller neighbour per axis, axes added in increasing order while they stay upwind). The
  // hottest loop: causal_solve's steps with the axes' fixed coefficients, sorted by axis index
  // and with 1 / Σc precomputed per subset of axes (a multiply, not a divide, per root).
  template <bool Interior>
  double first_order(std::int64_t j, const std::int64_t* x) const {
    double w[D];
    int axis[D];
    for (int k = 0; k < D; ++k)
      w[k] = std::min(neighbour<Interior>(j, x, k, -1), neighbour<Interior>(j, x, k, 1)), axis[k] = k;
    for (int a = 1; a < D; ++a)  // sort (w, axis) by w
      for (int b = a; b > 0 && w[b] < w[b - 1]; --b) std::swap(w[b], w[b - 1]), std::swap(axis[b], axis[b - 1]);
    const double wj = W(j);
    // One axis: u = w₀ + W h₀, no root needed.
    double u = w[0] + wj * h_[axis[0]];
    double a = c_[axis[0]], b = a * w[0], g = b * w[0];
    int subset = 1 << axis[0];
    for (int m = 1; m < D && u > w[m]; ++m) {
      const double cm = c_[axis[m]];
      a += cm, b += cm * w[m], g += cm * w[m] * w[m];
      subset |= 1 << axis[m];
      const double disc = b * b - a * (g - wj * wj);
      u = (b + std::sqrt(std::max(disc, 0.0))) * inverse_sum_[subset];  // Δ < 0 only by round-off
    }
    return u;
  }

  // The label of node j's smallest accepted neighbour.
  template <bool Interior>
  std::int32_t best_label(std::int64_t j, const std::int64_t* x) const {
    double best = kInf;
    std::int32_t label = -1;
    for (int k = 0; k < D; ++k)
      for (int side = -1; side <= 1; side += 2) {
        const double v = neighbour<Interior>(j, x, k, side);
        if (v < best) best = v, label = label_[j + side * stride_[k]];
      }
    return label;
  }

  // Second-order value (Sethian's upwind differences) where two upwind nodes are accepted and
  // monotone; falls back to the first-order value when the quadratic misbehaves.
  template <bool Interior>
  double second_order(std::int64_t i, const std::int64_t* x, double first) {
    if (o_.factored) return factored_second_order(i, x, first);
    double w[D], c[D], r[D];
    double max_support = -kInf;
    for (int k = 0; k < D; ++k) {
      double v1 = kInf, v2 = kInf;
      for (int side = -1; side <= 1; side += 2) {
        const double v = neighbour<Interior>(i, x, k, side);
        if (!(v < v1)) continue;
        v1 = v;
        v2 = kInf;
        if (Interior || inside(x[k] + 2 * side, k)) {
          const double far = accepted(i + 2 * side * stride_[k]);
          if (far <= v1) v2 = far;
        }
      }
      if (std::isfinite(v2)) {
        w[k] = (4 * v1 - v2) / 3, c[k] = 2.25 * c_[k], r[k] = h_[k] / 1.5;
      } else {
        w[k] = v1, c[k] = c_[k], r[k] = h_[k];
      }
      if (std::isfinite(v1)) max_support = std::max(max_support, v1);
    }
    if (!std::isfinite(max_support)) return first;
    const double u = causal_solve<D>(w, c, r, W(i));
    if (!std::isfinite(u) || u < max_support - 1e-12 * std::abs(u)) {
      ++result_.second_order_fallbacks;
      return first;
    }
    return u;
  }

  // Updates the neighbours of the just accepted node i (coordinates x).
  template <bool Interior>
  void relax_neighbours(std::int64_t i, const std::int64_t* x) {
    for (int k = 0; k < D; ++k)
      for (int side = -1; side <= 1; side += 2) {
        if (!Interior && !inside(x[k] + side, k)) continue;
        const std::int64_t j = i + side * stride_[k];
        if (flags_[j] & (kComputed | kFrozen | kBlocked)) continue;
        std::int64_t xj[3] = {x[0], x[1], x[2]};
        xj[k] += side;
        double u = first_order<Interior>(j, xj);
        std::int32_t label = -1;
        if (track_labels_) label = best_label<Interior>(j, xj);
        if (o_.factored && label >= 0) best_factored(j, xj, u, label);
        const bool lower = u < tentative(j) && u <= o_.max_distance;
        if (lower) {
          value_[j] = -u;
          if (track_labels_) label_[j] = label;
        }
        if (!lower && !(flags_[j] & kDeferred)) continue;
        const double key = tentative(j);
        if (!o_.heuristic && has_earlier_neighbour<Interior>(j, xj, key)) {
          flags_[j] |= kDeferred;
        } else {
          flags_[j] &= ~kDeferred;
          heap_.push(key + bound(xj), static_cast<std::int32_t>(j));
        }
      }
  }

  // Deferred pushes: a node whose neighbour waits in the queue with a smaller key is updated
  // again (to a value no larger) when that neighbour is accepted, which comes first, so its
  // push can wait until then: 1.25 pushes per node instead of 2.0 in 2D, 1.46 instead of 3.0
  // in 3D (measured from a generic point seed), and a smaller queue. The neighbour may itself
  // be deferred: it waits on one with a smaller key still, a chain that ends in the queue, so
  // every link is accepted first — no flag to read, no branch per neighbour (11 % faster in
  // 2D, 20 % in 3D, the same values). (Not with A*: its keys are not the values. Reading this
  // off first_order's loads instead was no faster.)
  template <bool Interior>
  bool has_earlier_neighbour(std::int64_t j, const std::int64_t* x, double key) const {
    double earliest = kInf;
    for (int k = 0; k < D; ++k)
      for (int side = -1; side <= 1; side += 2) {
        if (!Interior && !inside(x[k] + side, k)) continue;
        const double v = value_[j + side * stride_[k]];  // < 0: −tentative of a node in the front (or far: −inf)
        earliest = std::min(earliest, v < 0 ? -v : kInf);
      }
    return earliest < key;
  }

  // A* (Peyré & Cohen §3.2): a lower bound of the remaining distance to the one target,
  // W_min times the straight length, scaled by the heuristic weight.
  void prepare_heuristic() {
    if (!o_.heuristic) return;
    GEODESIA_REQUIRE(o_.targets.size() == 1 && o_.targets[0] >= 0 && o_.targets[0] < n_,
                     "the A* heuristic needs exactly one target inside the grid");
    coords(o_.targets[0], target_);
    w_min_ = 1;
    if (o_.cost) {
      w_min_ = kInf;
      for (std::int64_t i = 0; i < n_; ++i) w_min_ = std::min(w_min_, o_.cost[i]);
    }
  }
  double bound(const std::int64_t* x) const {
    if (!o_.heuristic) return 0.0;
    double s2 = 0;
    for (int k = 0; k < D; ++k) {
      const double dk = double(x[k] - target_[k]) * h_[k];
      s2 += dk * dk;
    }
    return o_.heuristic_weight * w_min_ * std::sqrt(s2);
  }

  void prepare_targets() {
    if (o_.targets.empty()) return;
    is_target_.assign(n_, 0);
    for (std::int64_t t : o_.targets) {
      GEODESIA_REQUIRE(t >= 0 && t < n_, "target " << t << " is out of range");
      targets_left_ += !is_target_[t];
      is_target_[t] = 1;
    }
  }

  // Exact seeds: nodes within seed_radius cells of each point (and visible from it past
  // obstacles) get W-averaged straight distances and are frozen.
  void place_seeds() {
    if (o_.factored)
      for (std::size_t k = 0; k < seeds_.size(); ++k)
        GEODESIA_REQUIRE(seeds_[k].label == static_cast<std::int32_t>(k), "factoring needs seed k to carry label k");
    for (const GridSeed& s : seeds_) {
      std::int64_t lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
      for (int k = 0; k < D; ++k) {
        GEODESIA_REQUIRE(std::isfinite(s.position[k]) && s.position[k] >= -0.5 && s.position[k] <= o_.shape[k] - 0.5,
                         "seed coordinate " << s.position[k] << " is outside the grid");
        lo[k] = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::ceil(s.position[k] - o_.seed_radius)));
        hi[k] = std::min<std::int64_t>(o_.shape[k] - 1, static_cast<std::int64_t>(std::floor(s.position[k] + o_.seed_radius)));
      }
      std::int64_t nearest = 0;
      for (int k = 0; k < D; ++k)
        nearest += std::min<std::int64_t>(o_.shape[k] - 1, std::max<std::int64_t>(0, std::llround(s.position[k]))) * stride_[k];
      const double wp = W(nearest);
      for (std::int64_t a = lo[0]; a <= hi[0]; ++a)
        for (std::int64_t b = lo[1]; b <= hi[1]; ++b)
          for (std::int64_t c = (D == 3 ? lo[2] : 0); c <= (D == 3 ? hi[2] : 0); ++c) {
            const std::int64_t idx[3] = {a, b, c};
            double dist2 = 0, cells2 = 0;
            std::int64_t lin = 0;
            for (int k = 0; k < D; ++k) {
              const double delta = idx[k] - s.position[k];
              dist2 += delta * delta * h_[k] * h_[k];
              cells2 += delta * delta;
              lin += idx[k] * stride_[k];
            }
            if (cells2 > o_.seed_radius * o_.seed_radius + 1e-12 || (flags_[lin] & kBlocked)) continue;
            if (o_.mask && hidden_from(s, idx, cells2)) continue;
            const double u = 0.5 * (wp + W(lin)) * std::sqrt(dist2);
            if (u < tentative(lin) && u <= o_.max_distance) {
              value_[lin] = -u;
              if (track_labels_) label_[lin] = s.label;
              flags_[lin] |= kFrozen;
              heap_.push(u + bound(idx), static_cast<std::int32_t>(lin));
            }
          }
    }
  }
  // Whether the straight segment from seed s to the node at idx crosses an obstacle.
  bool hidden_from(const GridSeed& s, const std::int64_t* idx, double cells2) const {
    const int steps = static_cast<int>(std::ceil(4 * std::sqrt(cells2))) + 1;
    for (int t = 1; t <= steps; ++t) {
      std::int64_t cell = 0;
      for (int k = 0; k < D; ++k) {
        const double x = s.position[k] + (idx[k] - s.position[k]) * t / steps;
        cell += std::min<std::int64_t>(o_.shape[k] - 1, std::max<std::int64_t>(0, std::llround(x))) * stride_[k];
      }
      if (flags_[cell] & kBlocked) return true;
    }
    return false;
  }

  // Source factoring (Fomel, Luo & Zhao 2009): u = T0 τ with T0 = |x − s| (physical) for the
  // seed s of the label given; τ is what the upwind differences approximate.
  double seed_distance(const std::int64_t* x, std::int32_t label, double* grad) const {
    const GridSeed& s = seeds_[static_cast<std::size_t>(label)];
    double t2 = 0, dx[3] = {0, 0, 0};
    for (int k = 0; k < D; ++k) dx[k] = (x[k] - s.position[k]) * h_[k], t2 += dx[k] * dx[k];
    const double t0 = std::sqrt(t2);
    if (grad)
      for (int k = 0; k < D; ++k) grad[k] = t0 > 0 ? dx[k] / t0 : 0.0;
    return t0;
  }
  // Σ_k (α_k τ − β_k)² = W² over a subset of axes, the smallest consistent root (each used axis
  // must see u grow away from its upwind neighbour), minimised over the subsets; inf if none.
  static double factored_solve(const double* alpha, const double* beta, const double* sign, const double* v, int m,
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
  }
  // The factored value of node i (coordinates x) for `label`'s seed, first or second order.
  double factored_value(std::int64_t i, const std::int64_t* x, std::int32_t label, int order) const {
    double g[3];
    const double t0 = seed_distance(x, label, g);
    if (!(t0 > 1e-12)) return kInf;
    double alpha[3], beta[3], sign[3], v[3];
    int m = 0;
    for (int k = 0; k < D; ++k) {
      double best_v = kInf, a = 0, b = 0, sg = 0;
      for (int side = -1; side <= 1; side += 2) {
        const std::int64_t y = x[k] + side;
        if (!inside(y, k)) continue;
        const std::int64_t j = i + side * stride_[k];
        // Only supports of this seed: τ = u / T0 means nothing for another seed's front.
        if (!(flags_[j] & kComputed) || label_[j] != label || !(value_[j] < best_v)) continue;
        std::int64_t xj[3] = {x[0], x[1], x[2]};
        xj[k] = y;
        const double tj = seed_distance(xj, label, nullptr);
        if (!(tj > 1e-12)) continue;
        const double tau1 = value_[j] / tj, h = h_[k];
        const double s = -side;  // the neighbour is upwind on the −s side: ∂u/∂x_k ≈ s (u − u_j)/h
        best_v = value_[j], sg = s;
        a = g[k] + s * t0 / h, b = s * t0 * tau1 / h;
        const std::int64_t y2 = x[k] + 2 * side;
        if (order == 2 && inside(y2, k)) {
          const std::int64_t j2 = i + 2 * side * stride_[k];
          std::int64_t x2[3] = {x[0], x[1], x[2]};
          x2[k] = y2;
          const double t2 = seed_distance(x2, label, nullptr);
          if ((flags_[j2] & kComputed) && label_[j2] == label && value_[j2] <= value_[j] && t2 > 1e-12) {
            const double tau2 = value_[j2] / t2;
            a = g[k] + s * 1.5 * t0 / h, b = s * t0 * (4 * tau1 - tau2) / (2 * h);
          }
        }
      }
      if (std::isfinite(best_v)) alpha[m] = a, beta[m] = b, sign[m] = sg, v[m] = best_v, ++m;
    }
    return m ? factored_solve(alpha, beta, sign, v, m, t0, W(i) * W(i)) : kInf;
  }
  double factored_second_order(std::int64_t i, const std::int64_t* x, double first) {
    const double u = factored_value(i, x, label_[i], 2);
    if (std::isfinite(u) && u <= first * (1 + 1e-3)) return u;
    ++result_.second_order_fallbacks;
    return first;
  }
  // Replaces (u, label) of node j by the best first-order factored value over the seeds of j's
  // accepted neighbours, when there is one.
  void best_factored(std::int64_t j, const std::int64_t* xj, double& u, std::int32_t& label) const {
    std::int32_t tried[6];
    int n_tried = 0;
    double best = kInf;
    std::int32_t best_label = label;
    for (int k = 0; k < D; ++k)
      for (int side = -1; side <= 1; side += 2) {
        if (!inside(xj[k] + side, k)) continue;
        const std::int64_t jj = j + side * stride_[k];
        if (!(flags_[jj] & kComputed) || std::find(tried, tried + n_tried, label_[jj]) != tried + n_tried) continue;
        tried[n_tried++] = label_[jj];  // each seed once (neighbours mostly share one)
        const double uf = factored_value(j, xj, label_[jj], 1);
        if (uf < best) best = uf, best_label = label_[jj];
      }
    if (std::isfinite(best)) u = best, label = best_label;
  }

  GridResult finish() {
    if (!track_labels_) label_.assign(n_, seeds_.empty() ? -1 : seeds_[0].label);
    for (std::int64_t i = 0; i < n_; ++i)
      if (!(flags_[i] & kComputed) || value_[i] > o_.max_distance) value_[i] = kInf, label_[i] = -1;
    result_.distance = std::move(value_);
    result_.label = std::move(label_);
    return std::move(result_);
  }

  const std::vector<GridSeed>& seeds_;
  const GridOptions& o_;
  const std::int64_t n_;
  std::int64_t stride_[3] = {1, 1, 1};
  double h_[3] = {1, 1, 1}, c_[3] = {1, 1, 1};  // spacing and 1 / spacing²
  double inverse_sum_[1 << D] = {};             // 1 / Σ c_k over each subset of axes
  std::vector<double> value_;  // accepted value, or −tentative
  std::vector<std::uint8_t> flags_;
  std::vector<std::int32_t> label_;
  bool track_labels_ = false;
  RadixHeap<std::int32_t, false, 8> heap_;  // a node is pushed again when its value drops; stale entries are skipped
  std::int64_t target_[3] = {0, 0, 0};
  double w_min_ = 1;
  std::vector<std::uint8_t> is_target_;
  std::size_t targets_left_ = 0;
  GridResult result_;
};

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
  if (o.dim == 2) return Marcher<2>(seeds, o, n).run();
  return Marcher<3>(seeds, o, n).run();
}

}  // namespace geodesia
