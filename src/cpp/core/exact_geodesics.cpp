#include "exact_geodesics.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <exception>
#include <stdexcept>
#include <system_error>
#include <thread>

#include "always_inline.h"
#include "front_exchange.h"
#include "plane_geometry.h"
#include "radix_heap.h"
#include "require.h"
#include "sweep_partition.h"
#include "zeroed_pages.h"

namespace geodesia {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTwoPi = 6.283185307179586;


// A window on half-edge h: the interval [b0, b1] of its edge (A at 0, B at length) lit by the
// (pseudo-)source s (sy ≤ 0, on the far side from the face it enters) at distance sigma.
struct Window {
  index_t half_edge;
  double b0, b1;
  Vec2 s;
  double sigma;
  index_t label;
  index_t origin;  // the pseudo-source vertex the light comes from, -1 for a source point
  double xi = 0;   // approximate mode: |D − exact| ≤ xi wherever the window carries a shortest path
};

inline double window_value(const Window& w, double x) { return w.sigma + norm(Vec2{x, 0} - w.s); }

// The window's smallest value given its values at b0 and b1: at an end, or σ + |s.y| where the
// source's foot lies inside (a push has the end values already: one square root saved).
inline double window_min_from_ends(const Window& w, double at_b0, double at_b1) {
  return w.s.x <= w.b0 ? at_b0 : w.s.x >= w.b1 ? at_b1 : w.sigma - w.s.y;
}

inline double window_min(const Window& w) {
  return window_min_from_ends(w, window_value(w, w.b0), window_value(w, w.b1));
}

// The ray from s through (x, 0) as its x-drift per unit of height (larger leans further to +x).
inline double ray_slope(Vec2 s, double x) { return (x - s.x) / (-s.y); }

// max |D_v − D_w| over [lo, hi]: at the ends or where the slopes agree, which after squaring is
// (x − v.x)|w.y| = ±(x − w.x)|v.y| — two linear equations.
double max_difference(const Window& v, const Window& w, double lo, double hi) {
  double best = 0;
  auto at = [&](double x) {
    if (x >= lo && x <= hi) best = std::max(best, std::abs(window_value(v, x) - window_value(w, x)));
  };
  at(lo), at(hi);
  const double vy = std::abs(v.s.y), wy = std::abs(w.s.y);
  if (std::abs(wy - vy) > 1e-300) at((v.s.x * wy - w.s.x * vy) / (wy - vy));
  if (wy + vy > 1e-300) at((v.s.x * wy + w.s.x * vy) / (wy + vy));
  return best;
}

// The points of (lo, hi) where D_a = D_b (at most 2, stored in x): the count.
// Squaring r_a + Δ = r_b twice (Δ = σ_a − σ_b) gives (X² − Δ²)x² + 2(XQ + Δ²a.x)x + Q² − Δ²R_a = 0
// with X = a.x − b.x, R = x² + y², Q = (R_b − R_a − Δ²)/2; roots are checked on the unsquared form.
int crossings(const Window& a, const Window& b, double lo, double hi, double x[2]) {
  const double delta = a.sigma - b.sigma, X = a.s.x - b.s.x;
  const double Ra = dot(a.s, a.s), Rb = dot(b.s, b.s), Q = (Rb - Ra - delta * delta) / 2;
  const double qa = X * X - delta * delta, qb = 2 * (X * Q + delta * delta * a.s.x), qc = Q * Q - delta * delta * Ra;
  double roots[2];
  int k = 0;
  if (std::abs(qa) < 1e-14 * (X * X + delta * delta)) {
    if (std::abs(qb) > 1e-300) roots[k++] = -qc / qb;
  } else {
    const double disc = qb * qb - 4 * qa * qc;
    if (disc < 0) return 0;
    const double sq = std::sqrt(disc), q = -0.5 * (qb + (qb < 0 ? -sq : sq));
    roots[k++] = q / qa;
    if (std::abs(q) > 1e-300) roots[k++] = qc / q;
  }
  const double scale = std::max({std::abs(a.sigma) + std::abs(a.s.y), hi - lo, 1e-300});
  int count = 0;
  for (int i = 0; i < k; ++i) {
    const double r = roots[i];
    if (r > lo && r < hi && std::abs(window_value(a, r) - window_value(b, r)) <= 1e-9 * scale) x[count++] = r;
  }
  return count;
}

// Window merging (Surazhsky et al. 2005, §4): two overlapping or abutting windows of one
// half-edge and source label become one over their union. The overlap is first split where
// the two distances cross (the partition MMP keeps; what each loses there is dominated by the
// other), then a virtual source s' at σ' keeps the outer end distances, D'(x0) = D_left(x0) and
// D'(x1) = D_right(x1) (s' is where two circles meet). Accepted when the merged fan contains
// both parents' outer rays (every point they light is still lit) and the carried bound
// ξ' = max(ξ) + δ, with δ = max |D' − D_parent| over each parent's part, stays within the budget
// (0.8 ε/(1+ε) × min D'). Along a shortest path |D − exact| ≤ ξ then stays ≤ 0.8 ε × the exact
// distance; the filters (vertex, one angle) compare these values as if exact, which the 0.2 ε
// left over covers in every measurement (not a proof).
bool merge_windows(const Window& a, const Window& b, double abut, double eps, Window& out) {
  if (a.label != b.label || !(a.s.y < 0) || !(b.s.y < 0)) return false;
  const bool a_left = a.b0 < b.b0 || (a.b0 == b.b0 && a.b1 <= b.b1);
  const Window& L = a_left ? a : b;
  const Window& R = a_left ? b : a;
  if (R.b0 > L.b1 + abut) return false;  // a gap
  // The same source (one pseudo-source's fan split by an apex and met again): the union is exact.
  const double same = 1e-2 * abut;  // 1e-12 of the edge
  if (L.origin == R.origin && L.sigma == R.sigma && std::abs(L.s.x - R.s.x) <= same && std::abs(L.s.y - R.s.y) <= same) {
    out = L;
    out.b1 = std::max(L.b1, R.b1), out.xi = std::max(L.xi, R.xi);
    return true;
  }
  if (!(eps > 0) || !(R.b1 > L.b1) || !(R.b0 > L.b0)) return false;  // one inside the other
  // The junction: L owns [L.b0, x*], R owns [x*, R.b1].
  double junction = L.b1;
  if (R.b0 < L.b1) {
    const double lo = R.b0, hi = L.b1;
    const double f_lo = window_value(L, lo) - window_value(R, lo), f_hi = window_value(L, hi) - window_value(R, hi);
    double x[2];
    const int k = crossings(L, R, lo, hi, x);
    if (k == 0 && f_lo > 0 && f_hi > 0) junction = R.b0;        // R is shorter over the whole overlap
    else if (k == 0 && f_lo <= 0 && f_hi <= 0) junction = L.b1;  // L is
    else if (k == 1 && f_lo <= 0 && f_hi >= 0) junction = x[0];  // L on the left, R on the right
    else return false;  // two crossings, or R better left of L: not one partition point
  }
  const double x0 = L.b0, x1 = R.b1, len = x1 - x0;
  const double d0 = window_value(L, x0), d1 = window_value(R, x1);
  // Merges spend at most 0.8 of the bound: the filters compare the approximate values as if
  // exact, and the rest is their margin (measured: every error stays below 0.8 ε).
  const double budget = 0.8 * eps / (1 + eps);
  if (std::max(L.xi, R.xi) > budget * std::min(d0, d1)) return false;
  if (R.b0 >= L.b1 && std::abs(window_value(L, L.b1) - window_value(R, R.b0)) > 2 * budget * std::min(d0, d1))
    return false;  // a jump at the joint costs at least half of it
  const double candidates[3] = {L.sigma, R.sigma, 0.5 * (L.sigma + R.sigma)};
  bool found = false;
  for (double sigma : candidates) {
    const double r0 = d0 - sigma, r1 = d1 - sigma;
    if (!(r0 > 0 && r1 > 0) || r0 + r1 < len || std::abs(r0 - r1) > len) continue;
    const double sx = x0 + (r0 * r0 - r1 * r1 + len * len) / (2 * len);
    const double h2 = r0 * r0 - (sx - x0) * (sx - x0);
    if (!(h2 > 1e-12 * len * len)) continue;
    Window m{L.half_edge, x0, x1, {sx, -std::sqrt(h2)}, sigma, L.label, L.origin == R.origin ? L.origin : -1};
    if (ray_slope(m.s, x0) > ray_slope(L.s, x0) + 1e-12 || ray_slope(m.s, x1) < ray_slope(R.s, x1) - 1e-12) continue;
    // Cheap necessary tests first: the gaps at the joint and at the middle of each parent's part
    // alone must fit the budget (min D' ≤ d0, d1). Most candidates fail at small ε, and the
    // exact maximum (below) costs four times as many square roots.
    const double room = budget * std::min(d0, d1) - std::max(L.xi, R.xi);
    if (std::abs(window_value(m, junction) - window_value(L, junction)) > room) continue;
    const double mid_l = 0.5 * (L.b0 + junction), mid_r = 0.5 * (junction + R.b1);
    if (std::abs(window_value(m, mid_l) - window_value(L, mid_l)) > room ||
        std::abs(window_value(m, mid_r) - window_value(R, mid_r)) > room)
      continue;
    m.xi = std::max(L.xi, R.xi) + std::max(max_difference(m, L, L.b0, junction), max_difference(m, R, junction, R.b1));
    if (m.xi <= budget * window_min(m) && (!found || m.xi < out.xi)) out = m, found = true;
  }
  return found;
}

// Where the line from s through (x, 0) meets the segment P -> Q (parameter along it), or NaN.
inline double ray_hit(Vec2 s, double x, Vec2 p, Vec2 q) {
  const Vec2 d{x - s.x, -s.y}, e = q - p;
  const double den = cross(d, e);
  if (std::abs(den) < 1e-300) return std::nan("");
  return cross(p - s, d) / den;  // p + t e on the ray: cross(p + t e − s, d) = 0
}

// A window propagated on a half-edge, kept for trimming later ones. All zero: none (empty [0, 0]).
struct Recent {
  double b0, b1;
  Vec2 s;
  double sigma;
};
// The last window only: two cut 0.7-9 % fewer windows (3, 4 or 8 hardly more) for no time
// gained, and the per-half-edge records are most of a sweep's memory (64 bytes each, not 104:
// armadillo's peak 52 -> 43 MiB). Single-precision copies were tried: their rounding margin
// let 5-50 % more windows through.
constexpr int kRecent = 1;

// What a sweep keeps per half-edge, in one record (a window reads and writes it all: one cache
// line). All zero bits is the empty state.
struct EdgeState {
  Recent recent[kRecent];
  double apex_best, apex_point;  // the one-angle rule's best path to the apex (when has_apex)
  std::uint8_t recent_next, has_apex, touched;
};
static_assert(sizeof(EdgeState) <= 64, "one cache line per half-edge");

// The per-half-edge records, reused by the next sweep on the same thread: only the records a
// sweep wrote are reset, so a query stopped early (max_distance, targets) costs what it touches,
// not O(half-edges) of initialisation (fandisk: 1.4 ms per call before). The memory comes zeroed
// from the system, so pages a sweep never touches cost nothing (a parallel sweep's threads each
// touch about half). After a sweep that wrote much of it, the memory is released instead of kept.
struct SweepScratch {
  ZeroedArray<EdgeState> state;
  std::vector<index_t> touched;
  bool in_use = false;

  void begin(std::size_t n_half_edges) {
    in_use = true;
    if (state.size() != n_half_edges) state = ZeroedArray<EdgeState>(n_half_edges), touched.clear();
  }
  EdgeState& touch(index_t h) {
    EdgeState& e = state[h];
    if (!e.touched) e.touched = 1, touched.push_back(h);
    return e;
  }
  void end() {
    in_use = false;
    if (4 * touched.size() > state.size()) {  // a wide sweep: give the memory back
      state = ZeroedArray<EdgeState>(), touched = {};
      return;
    }
    for (index_t h : touched) std::memset(&state[h], 0, sizeof(EdgeState));
    touched.clear();
  }
};

// A vertex's new best path, mailed to the other thread of a parallel sweep when the vertex is a
// pseudo-source with faces on both sides (each thread emits the vertex's fan over its own faces).
struct VertexNews {
  index_t v, label, face, origin;
  double value, angle, sigma, xi;
};

// A sweep by two threads: each propagates the windows on its own faces (per-half-edge state is
// then never shared), keeps its own copy of the vertex distances (pruning with an upper bound
// that may lag the other's is still exact) and mails windows that cross onto the other's faces.
struct ParallelSweep {
  std::vector<std::uint8_t> owner;  // per face: 0 or 1
  std::vector<std::uint8_t> sides;  // per vertex: bit t set when thread t owns one of its faces
  // Per face, its rank among its owner's faces: each thread's per-half-edge records cover its
  // own faces only, densely (indexed by half-edge, both would touch pages all over the mesh).
  std::vector<index_t> rank;
  index_t owned[2] = {0, 0};
  FrontExchange<Window, VertexNews> exchange;
};

// A caller's order (nullptr: none), checked to be a permutation of [0, n).
std::vector<index_t> checked_order(const index_t* order, index_t n, const char* what) {
  if (order == nullptr) return {};
  std::vector<index_t> out(order, order + n);
  std::vector<char> seen(n, 0);
  for (index_t k = 0; k < n; ++k) {
    GEODESIA_REQUIRE(out[k] >= 0 && out[k] < n && !seen[out[k]], what << " order is not a permutation (entry " << k << ")");
    seen[out[k]] = 1;
  }
  return out;
}

std::vector<index_t> inverse_order(const std::vector<index_t>& order) {
  std::vector<index_t> out(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) out[order[k]] = static_cast<index_t>(k);
  return out;
}

// The renumbered faces, vertex -> faces and face components: all a sweep reads (nullptr when not
// renumbered). Built directly (not by build_connectivity): its transient arrays, freed into the
// heap, kept the resident size 19 MB higher on ogre through the sweep.
std::unique_ptr<MeshConnectivity> renumbered_connectivity(const MeshConnectivity& m, const std::vector<index_t>& vertex_user,
                                                          const std::vector<index_t>& vertex_inner,
                                                          const std::vector<index_t>& face_user,
                                                          const std::vector<index_t>& face_inner) {
  if (face_user.empty()) return nullptr;
  auto r = std::make_unique<MeshConnectivity>();
  r->n_vertices = m.n_vertices, r->n_faces = m.n_faces, r->n_components = m.n_components;
  r->faces.resize(3 * static_cast<std::size_t>(m.n_faces));
  r->face_component.resize(m.n_faces);
  for (index_t g = 0; g < m.n_faces; ++g) {
    for (int i = 0; i < 3; ++i) r->faces[3 * g + i] = vertex_inner[m.faces[3 * face_user[g] + i]];
    r->face_component[g] = m.face_component[face_user[g]];
  }
  r->vertex_face_offsets.assign(static_cast<std::size_t>(m.n_vertices) + 1, 0);
  r->vertex_faces.resize(m.vertex_faces.size());
  for (index_t k = 0; k < m.n_vertices; ++k) {
    const index_t v = vertex_user[k], begin = m.vertex_face_offsets[v], end = m.vertex_face_offsets[v + 1];
    index_t* out = r->vertex_faces.data() + r->vertex_face_offsets[k];
    for (index_t j = begin; j < end; ++j) out[j - begin] = face_inner[m.vertex_faces[j]];
    std::sort(out, out + (end - begin));  // increasing, as in any connectivity
    r->vertex_face_offsets[k + 1] = r->vertex_face_offsets[k] + (end - begin);
  }
  return r;
}

}  // namespace

ExactGeodesicMesh::ExactGeodesicMesh(const MeshConnectivity& caller, const double* caller_lengths, std::int64_t n_lengths,
                                     const index_t* vertex_order, const index_t* face_order)
    : user(caller),
      vertex_user(checked_order(vertex_order, caller.n_vertices, "vertex")),
      face_user(checked_order(face_order, caller.n_faces, "face")),
      vertex_inner(inverse_order(vertex_user)),
      face_inner(inverse_order(face_user)),
      renumbered_(vertex_user.empty() == face_user.empty()
                      ? renumbered_connectivity(caller, vertex_user, vertex_inner, face_user, face_inner)
                      : throw std::invalid_argument("give both vertex and face orders, or neither")),
      mesh(renumbered_ ? *renumbered_ : caller) {
  const MeshConnectivity& u = caller;  // checked in the caller's numbering: errors name its edges
  GEODESIA_REQUIRE(n_lengths == u.n_edges(), "expected " << u.n_edges() << " edge lengths, got " << n_lengths);
  GEODESIA_REQUIRE(u.nonmanifold_edges.empty(),
                   "exact geodesics need an edge-manifold mesh; edge " << u.nonmanifold_edges.front() << " has "
                                                                         << (u.edge_face_offsets[u.nonmanifold_edges.front() + 1] -
                                                                             u.edge_face_offsets[u.nonmanifold_edges.front()])
                                                                         << " faces");
  GEODESIA_REQUIRE(u.inconsistent_edges.empty(), "exact geodesics need consistently oriented faces; edge "
                                                     << (u.inconsistent_edges.empty() ? -1 : u.inconsistent_edges.front())
                                                     << " is not");
  double total = 0;
  for (std::int64_t e = 0; e < n_lengths; ++e) {
    GEODESIA_REQUIRE(std::isfinite(caller_lengths[e]) && caller_lengths[e] > 0, "edge " << e << " has length " << caller_lengths[e]);
    total += caller_lengths[e];
  }
  scale = n_lengths ? total / n_lengths : 1;
  const MeshConnectivity& m = mesh;
  // The caller's edge of inner half-edge h (edge i of an inner face is edge i of its caller face).
  auto edge_of = [&](index_t h) { return u.face_edges[3 * user_face(h / 3) + h % 3]; };
  auto length = [&](index_t h) { return caller_lengths[edge_of(h)]; };
  const index_t nf = m.n_faces;
  // On huge pages: windows read these records at the front's scattered places (ogre's 15 MB
  // span 3,600 small pages, beyond the TLB's reach; 2-3 % faster on two threads).
  assign_on_huge_pages(half_edges, 3 * static_cast<std::size_t>(nf), HalfEdge{});
  std::vector<index_t> first(u.n_edges(), -1);
  for (index_t f = 0; f < nf; ++f)
    for (int i = 0; i < 3; ++i) {
      const index_t h = 3 * f + i;
      const double l = length(h);
      const double lac = length(3 * f + (i + 2) % 3);
      const double lbc = length(3 * f + (i + 1) % 3);
      const double cx = (l * l + lac * lac - lbc * lbc) / (2 * l);
      const double cy2 = lac * lac - cx * cx;
      const bool flat = !(cy2 > 1e-24 * l * l);
      // Folded zero-area faces (apex beyond the long side's ends) are not crossed: count them.
      if (flat && i == 0) {
        const bool folded = [&] {
          for (int k = 0; k < 3; ++k) {
            const double a = length(3 * f + k), b = length(3 * f + (k + 1) % 3), c = length(3 * f + (k + 2) % 3);
            if (a >= b && a >= c) return std::abs(a - (b + c)) > 1e-9 * a;  // the longest side must be the sum
          }
          return false;
        }();
        n_degenerate += folded;
      }
      half_edges[h] = {l, cx, flat ? 0.0 : std::sqrt(cy2), -1,
                       {m.faces[h], m.faces[3 * f + (i + 1) % 3], m.faces[3 * f + (i + 2) % 3]}};
      const index_t e = edge_of(h);
      if (first[e] < 0) {
        first[e] = h;
      } else {
        half_edges[h].twin = first[e];
        half_edges[first[e]].twin = h;
      }
    }
  // Pseudo-sources: boundary vertices and saddles (angle sum above 2π).
  std::vector<double> theta(m.n_vertices, 0.0);
  for (index_t f = 0; f < nf; ++f)
    for (int i = 0; i < 3; ++i) {
      const HalfEdge& h = half_edges[3 * f + i];  // the angle at corner i, between AB and AC
      theta[m.faces[3 * f + i]] += std::atan2(h.cy, h.cx);
    }
  total_angle = theta;
  corner_angle.resize(3 * static_cast<std::size_t>(nf));
  for (index_t h = 0; h < 3 * nf; ++h) corner_angle[h] = std::atan2(half_edges[h].cy, half_edges[h].cx);
  // Fans: walk counter-clockwise around each vertex across the edge (v, C) of face (v, B, C).
  fan_offsets.assign(static_cast<std::size_t>(m.n_vertices) + 1, 0);
  single_fan.assign(m.n_vertices, 1);
  fan_faces.reserve(m.vertex_faces.size());
  for (index_t v = 0; v < m.n_vertices; ++v) {
    const index_t begin = m.vertex_face_offsets[v], end = m.vertex_face_offsets[v + 1];
    auto corner = [&](index_t f) { int c = 0; while (m.faces[3 * f + c] != v) ++c; return c; };
    index_t start = begin < end ? m.vertex_faces[begin] : -1;
    // A boundary vertex starts at the face whose clockwise neighbour (across (v, B)) is missing.
    for (index_t k = begin; k < end; ++k) {
      const index_t f = m.vertex_faces[k];
      if (half_edges[3 * f + corner(f)].twin < 0) { start = f; break; }
    }
    double angle = 0;
    index_t f = start;
    index_t count = 0;
    while (f >= 0 && count < end - begin) {
      const int c = corner(f);
      fan_faces.push_back(f);
      fan_start.push_back(angle);
      angle += corner_angle[3 * f + c];
      ++count;
      const index_t t = half_edges[3 * f + (c + 2) % 3].twin;  // across (C, v)
      f = t < 0 ? -1 : t / 3;
      if (f == start) break;
    }
    if (count != end - begin) single_fan[v] = 0;  // a bow-tie: several fans
    fan_offsets[v + 1] = static_cast<index_t>(fan_faces.size());
  }
  pseudo_source.assign(m.n_vertices, 0);
  // Flat vertices (Θ = 2π) are not pseudo-sources: straight paths through them are limits of
  // window rays on both sides, and emitting fans there multiplies the windows tenfold.
  for (index_t v = 0; v < m.n_vertices; ++v) pseudo_source[v] = theta[v] > kTwoPi + 1e-6;
  for (index_t e : u.boundary_edges) {
    pseudo_source[inner_vertex(u.edges[2 * e])] = 1;
    pseudo_source[inner_vertex(u.edges[2 * e + 1])] = 1;
  }
}

double ExactGeodesicMesh::fan_angle(index_t v, index_t f, double beta) const {
  for (index_t k = fan_offsets[v]; k < fan_offsets[v + 1]; ++k)
    if (fan_faces[k] == f) return fan_start[k] + beta;
  return std::nan("");
}

bool ExactGeodesicMesh::fan_is_open(index_t v) const {
  const index_t f = fan_faces[fan_offsets[v]];
  return half_edges[3 * f + corner_of(mesh, f, v)].twin < 0;
}

namespace {

// One thread's sweep: all of it (par == nullptr), or thread `me`'s part of a parallel one.
ExactResult sweep(const ExactGeodesicMesh& em, const std::vector<ExactSource>& sources, const ExactOptions& options,
                  ParallelSweep* par, int me) {
  const MeshConnectivity& m = em.mesh;
  const index_t n = m.n_vertices, nf = m.n_faces;
  GEODESIA_REQUIRE(!(options.max_distance < 0), "max_distance must be >= 0");
  GEODESIA_REQUIRE(options.epsilon >= 0 && options.epsilon < 1, "epsilon must be in [0, 1)");
  const double R = options.max_distance;
  const double eps = options.epsilon;
  const bool approximate = eps > 0;
  const double tol = 1e-10;  // relative to the local edge length
  const std::int64_t max_windows = options.max_windows > 0 ? options.max_windows : 400 * std::int64_t(std::max<index_t>(nf, 1));

  ExactResult r;
  r.distance.assign(n, kInf);
  r.label.assign(n, -1);
  std::vector<double>& d = r.distance;
  // Approximate mode: each vertex's error bound (that of the window or path that set it), and the
  // largest bound of any window so far (the queue minimum may then dip by that much).
  std::vector<double> xi_v(approximate ? n : 0, 0.0);
  double xi_max = 0;
  auto vertex_xi = [&](index_t v) { return approximate ? xi_v[v] : 0.0; };

  // Per-half-edge state (the one-angle rule's best apex path, the recent windows): per-thread
  // scratch, reset where this sweep wrote it, so a local query costs what it touches.
  thread_local SweepScratch kept;
  SweepScratch fresh;  // a nested sweep on this thread (none today) must not share `kept`
  SweepScratch& scratch = kept.in_use ? fresh : kept;
  scratch.begin(par ? 3 * static_cast<std::size_t>(par->owned[me]) : em.half_edges.size());
  // The record of half-edge h (of this thread's faces).
  auto record = [&](index_t h) -> index_t { return par ? 3 * par->rank[h / 3] + h % 3 : h; };
  struct Release {
    SweepScratch& s;
    ~Release() { s.end(); }
  } release{scratch};

  std::vector<Window> pool;
  pool.reserve((par ? 2 : 4) * static_cast<std::size_t>(nf) + 16);
  // A parallel sweep's mail: windows crossing onto the other thread's faces, and news of shared
  // pseudo-sources (not sent while seeding, which both threads do alike, nor while applying news).
  auto mine = [&](index_t f) { return par == nullptr || par->owner[f] == me; };
  std::vector<Window> out_windows, in_windows;
  std::vector<VertexNews> out_news, in_news;
  bool seeding = true, applying_news = false;
  // (key, id): windows id >= 0, vertex events ~v. Keys never fall below the last popped one (a
  // child is farther than its parent, a vertex no nearer than the window that lit it), so a
  // monotone radix heap serves; keys come back as pushed (vertex events compare them with d).
  // Ordered to a fiftieth of the mean edge, not by the keys' bits (which puts a front a few edges
  // wide 11 hex digits deep and moves each entry about 11 times): the order only decides how much
  // pruning happens early, never the result. Keys within one quantum come out last in, first
  // out — a window's children, pushed on top, are taken next while their faces are still in
  // cache — and the next window is known, so its record is fetched ahead. Against a millionth
  // of an edge (a bucket then holds one window in ten): 1-3 % more windows, 13-27 % less time
  // (two threads, ogre and the macaque; 0.1 edge: 4-9 % more windows and no faster). The
  // stopping tests allow for the quantum.
  const double quantum = 2e-2 * em.scale;
  RadixHeap<std::int64_t, true, 4, true> queue(quantum);
  std::vector<std::int64_t> free_ids;
  // Approximate mode: the windows waiting on each half-edge (a doubly linked list through the
  // pool) so that a new window can merge with them; a merged-away window stays in the queue as
  // dead until popped.
  // (Exact mode keeps none: same-source unions alone do not pay for the lists.)
  std::vector<std::int64_t> pending_head(approximate ? em.half_edges.size() : 0, -1), pending_next, pending_prev;
  std::vector<char> alive;

  auto vertex_of = [&](index_t h, int k) { return em.half_edges[h].vertex[k]; };  // k: 0 A, 1 B, 2 C
  // Where each vertex's best path came from: a face and the direction back along the path, as an
  // angle in the frame of the face's half-edge leaving the vertex (-1: unknown, emit a full fan).
  // With the distance σ at the path's last bend (`in_sigma`) and that bend's vertex (`in_origin`,
  // -1: the source point), this is all a straight back-trace needs to rebuild the exact path.
  std::vector<index_t>& in_face = r.in_face;
  std::vector<double>& in_angle = r.in_angle;
  in_face.assign(n, -1);
  in_angle.assign(n, 0.0);
  r.in_sigma.assign(n, 0.0);
  r.in_origin.assign(n, -1);
  // `angle` is a callable: the direction is only worked out (atan2) when the value improves.
  auto relax_with = [&](index_t v, double value, index_t label, index_t face, auto&& angle, double sigma,
                        index_t origin, double xi) {
    if (value < d[v] && value - xi <= R) {
      if (approximate) xi_v[v] = xi;
      // A tie within round-off keeps the first arrival's path: a later one may be the same ray
      // seen through a window that wraps around v, whose recorded direction is meaningless.
      if (!(value > d[v] - 1e-12 * em.scale)) {
        in_face[v] = face;
        in_angle[v] = angle();
        r.in_sigma[v] = sigma;
        r.in_origin[v] = origin;
      }
      d[v] = value;
      r.label[v] = label;
      if (em.pseudo_source[v]) {
        queue.push(value, ~static_cast<std::int64_t>(v));
        if (par && (par->sides[v] >> (1 - me) & 1) && !seeding && !applying_news)
          out_news.push_back({v, label, in_face[v], r.in_origin[v], value, in_angle[v], r.in_sigma[v], xi});
      }
    }
  };
  auto relax = [&](index_t v, double value, index_t label, index_t face = -1, double angle = 0.0,
                   double sigma = 0.0, index_t origin = -1, double xi = 0.0) {
    relax_with(v, value, label, face, [angle] { return angle; }, sigma, origin, xi);
  };
  // The angle of point q (in the frame of half-edge h) seen from corner k of h's face, in the
  // frame of the half-edge leaving that corner (corner at 0, next corner on +x).
  auto angle_from = [&](index_t h, int k, Vec2 q) {
    const ExactGeodesicMesh::HalfEdge& he = em.half_edges[h];
    const Vec2 pts[3] = {{0, 0}, {he.length, 0}, {he.cx, he.cy}};
    const Vec2 o = pts[k], nxt = pts[(k + 1) % 3];
    const Vec2 u = (1.0 / norm(nxt - o)) * (nxt - o);
    const Vec2 rel = q - o;
    return std::atan2(cross(u, rel), dot(rel, u));
  };
  // Drops a window dominated at its ends by paths through the edge's endpoints (vertex filter),
  // given its values at b0 and b1.
  auto dominated_at_ends = [&](const Window& w, double at_b0, double at_b1) {
    const index_t va = vertex_of(w.half_edge, 0), vb = vertex_of(w.half_edge, 1);
    const double l = em.half_edges[w.half_edge].length;
    const double margin = tol * em.scale;
    return at_b1 > d[va] + w.b1 + margin || at_b0 > d[vb] + (l - w.b0) + margin;
  };
  auto dominated = [&](const Window& w) { return dominated_at_ends(w, window_value(w, w.b0), window_value(w, w.b1)); };
  // Point-to-point queries (at most 8 targets, positions given): a window cannot help a target
  // when even its nearest point plus the straight 3D distance on to the target — a lower bound of
  // any path through it — exceeds the target's current (upper-bound) distance.
  // `target_upper` (say graph distances) gives each target a finite bound from the start.
  std::vector<std::pair<index_t, double>> bound_targets;  // (target, upper bound of its distance)
  if (options.positions != nullptr && !options.targets.empty() && options.targets.size() <= 8) {
    for (std::size_t i = 0; i < options.targets.size(); ++i) {
      const double upper = i < options.target_upper.size() ? options.target_upper[i] : kInf;
      bound_targets.emplace_back(options.targets[i], upper >= 0 ? upper : kInf);  // NaN/negative: none
    }
  }
  auto useless_for_targets = [&](const Window& w, double key) {
    if (bound_targets.empty()) return false;
    const double* pa = options.positions + 3 * vertex_of(w.half_edge, 0);
    const double* pb = options.positions + 3 * vertex_of(w.half_edge, 1);
    const double l = em.half_edges[w.half_edge].length;
    const double t0 = w.b0 / l, t1 = w.b1 / l;
    for (const auto& [t, upper] : bound_targets) {
      const double best = std::min(d[t], upper);
      if (!(best < kInf)) return false;
      const double* q = options.positions + 3 * t;
      // Distance from q to the segment pa + s (pb - pa), s in [t0, t1].
      double e[3], rel[3], ee = 0, er = 0;
      for (int i = 0; i < 3; ++i) e[i] = pb[i] - pa[i], rel[i] = q[i] - pa[i], ee += e[i] * e[i], er += e[i] * rel[i];
      const double s = std::min(std::max(ee > 0 ? er / ee : t0, t0), t1);
      double gap = 0;
      for (int i = 0; i < 3; ++i) gap += (rel[i] - s * e[i]) * (rel[i] - s * e[i]);
      if (key + std::sqrt(gap) <= best + tol * em.scale) return false;
    }
    return true;
  };
  auto unlink = [&](std::int64_t id) {
    const std::int64_t p = pending_prev[id], q = pending_next[id];
    (p >= 0 ? pending_next[p] : pending_head[pool[id].half_edge]) = q;
    if (q >= 0) pending_prev[q] = p;
  };
  // The last windows propagated on each half-edge (MMP's edge partition, in small): a later window
  // is cut where one of them is shorter by a margin. Where D_u(p) < D_w(p), any path through p
  // along w is no shorter than u's path to p bent there, and a bent path is never the shortest.
  // Approximate mode: like the vertex and one-angle filters, this compares the values as if exact
  // (a margin of both ξ made the mode slower than exact below ε = 1e-2); the merges' 0.2 ε reserve
  // covers it in every measurement (errors 0.5–0.75 ε, unchanged).
  // Narrows w to where neither beats it; false when nothing is left.
  auto trim_by_recent = [&](Window& w) {
    const double margin = tol * em.scale;
    const Recent* slots = scratch.touch(record(w.half_edge)).recent;
    for (int k = 0; k < kRecent; ++k) {
      const Recent& u = slots[k];
      const double lo = std::max(w.b0, u.b0), hi = std::min(w.b1, u.b1);
      if (!(hi > lo)) continue;
      // D_w − D_u on [lo, hi]: extreme at the ends or where the two sources and p are collinear.
      auto gap = [&](double x) { return w.sigma + norm(Vec2{x, 0} - w.s) - u.sigma - norm(Vec2{x, 0} - u.s); };
      double worst = std::min(gap(lo), gap(hi));
      if (std::abs(u.s.y - w.s.y) > 1e-300) {
        const double xs = w.s.x + (u.s.x - w.s.x) * (-w.s.y) / (u.s.y - w.s.y);
        if (xs > lo && xs < hi) worst = std::min(worst, gap(xs));
      }
      if (worst > margin) {  // u is shorter over the whole overlap
        if (lo <= w.b0 && hi >= w.b1) return false;
        if (lo <= w.b0) w.b0 = hi;
        else if (hi >= w.b1) w.b1 = lo;
      }
    }
    return w.b1 - w.b0 > tol * em.half_edges[w.half_edge].length;
  };
  auto remember = [&](const Window& w) {
    EdgeState& e = scratch.state[record(w.half_edge)];  // touched by trim_by_recent(w)
    e.recent[e.recent_next] = {w.b0, w.b1, w.s, w.sigma};
    e.recent_next = static_cast<std::uint8_t>((e.recent_next + 1) % kRecent);
  };
  constexpr int scan_cap = 2;
  auto push_window = [&](Window w) GEODESIA_ALWAYS_INLINE {
    const double l = em.half_edges[w.half_edge].length;
    if (!(w.b1 - w.b0 > tol * l)) return;
    const double at_b0 = window_value(w, w.b0), at_b1 = window_value(w, w.b1);
    double key = window_min_from_ends(w, at_b0, at_b1);
    if (key - w.xi > R || dominated_at_ends(w, at_b0, at_b1) || useless_for_targets(w, key)) return;
    if (!mine(w.half_edge / 3)) {  // the other thread's face (seeds: it makes this window itself)
      if (!seeding) out_windows.push_back(w);
      return;
    }
    if (approximate) {  // merge with waiting windows of this half-edge while the bound allows
      // The two most recent only (the list is newest first): neighbours on the front arrive together.
      for (bool merged = true; merged;) {
        merged = false;
        int scanned = 0;
        for (std::int64_t p = pending_head[w.half_edge]; p >= 0 && scanned < scan_cap; p = pending_next[p], ++scanned) {
          Window m;
          if (!merge_windows(pool[p], w, tol * l, eps, m)) continue;
          unlink(p);
          alive[p] = 0;
          w = m, merged = true, ++r.merges;
          break;
        }
      }
      key = window_min(w);
      xi_max = std::max(xi_max, w.xi);
    }
    std::int64_t id;
    if (!free_ids.empty()) {
      id = free_ids.back();
      free_ids.pop_back();
      pool[id] = w;
    } else {
      id = static_cast<std::int64_t>(pool.size());
      pool.push_back(w);
      if (approximate) pending_next.push_back(-1), pending_prev.push_back(-1), alive.push_back(1);
    }
    if (approximate) {
      alive[id] = 1;
      pending_prev[id] = -1, pending_next[id] = pending_head[w.half_edge];
      if (pending_next[id] >= 0) pending_prev[pending_next[id]] = id;
      pending_head[w.half_edge] = id;
    }
    queue.push(key, id);
#if defined(__GNUC__)
    // Popped later, the window first reads its half-edge's record and trimming state: likely
    // misses in fresh ground, fetched now while the parent face is still being worked on.
    __builtin_prefetch(&em.half_edges[w.half_edge]);
    __builtin_prefetch(&scratch.state[record(w.half_edge)]);
#endif
    r.max_queue = std::max<std::int64_t>(r.max_queue, static_cast<std::int64_t>(queue.size()));
  };
  // Windows leaving a point source at position p of face f (given in f's half-edge frames) into
  // the three neighbouring faces, with the source unfolded into each neighbour's frame.
  auto emit_from_point = [&](index_t f, int corner_or_minus1, const double bary[3], double sigma, index_t label,
                             index_t origin) {
    // Position of the point in the frame of half-edge 3f + i: corners A = 0, B = (l, 0), C = (cx, cy).
    for (int i = 0; i < 3; ++i) {
      const index_t h = 3 * f + i;
      if (corner_or_minus1 == (i + 2) % 3 || corner_or_minus1 < 0) {
        const ExactGeodesicMesh::HalfEdge& he = em.half_edges[h];
        if (he.twin < 0) continue;
        // The point in this half-edge's frame, then mirrored into the twin's frame (the twin runs
        // B -> A with the neighbour at y > 0, so our face is at y < 0 there).
        const Vec2 p = bary[i] * Vec2{0, 0} + bary[(i + 1) % 3] * Vec2{he.length, 0} + bary[(i + 2) % 3] * Vec2{he.cx, he.cy};
        const Vec2 s{he.length - p.x, -p.y};
        push_window({he.twin, 0.0, em.half_edges[he.twin].length, s, sigma, label, origin});
      }
    }
  };

  // The windows of pseudo-source v: into the faces around it, but only over the directions its
  // incoming path cannot reach straight (at least π away on both sides: the shadow), unless the
  // incoming direction is unknown (sources) or v joins several fans.
  auto emit_fan_face = [&](index_t f, int c, double beta0, double beta1) {
    if (!mine(f)) return;  // the other thread emits over its faces
    const index_t hb = 3 * f + (c + 1) % 3;  // the edge opposite v: B -> C
    const ExactGeodesicMesh::HalfEdge& opp = em.half_edges[hb];
    if (opp.twin < 0) return;
    const ExactGeodesicMesh::HalfEdge& vb = em.half_edges[3 * f + c];  // frame: v = 0, B on +x
    if (vb.degenerate()) return;
    const double theta = em.corner_angle[3 * f + c];
    beta0 = std::max(0.0, beta0 - 1e-9), beta1 = std::min(theta, beta1 + 1e-9);
    if (!(beta1 > beta0)) return;
    const Vec2 Bp{vb.length, 0}, Cp{vb.cx, vb.cy};
    // Where the ray at angle β from v meets B -> C (parameter t), then x in the twin's frame (C -> B).
    auto hit = [&](double beta) {
      const Vec2 dir{std::cos(beta), std::sin(beta)}, e = Cp - Bp;
      const double den = cross(dir, e);  // B + t e on the ray: cross(B + t e, dir) = 0
      double tt = std::abs(den) < 1e-300 ? 0.0 : cross(Bp, dir) / den;
      tt = std::min(std::max(tt, 0.0), 1.0);
      return (1 - tt) * opp.length;
    };
    const double x0 = hit(beta1), x1 = hit(beta0);
    // v in the twin's frame: the opposite half-edge B -> C has v as its apex at (cx, cy); the
    // twin runs C -> B with our face below.
    const Vec2 s{opp.length - opp.cx, -opp.cy};
    const index_t v = em.mesh.faces[3 * f + c];
    push_window({opp.twin, std::min(x0, x1), std::max(x0, x1), s, d[v], r.label[v], v, vertex_xi(v)});
  };
  auto emit_fan = [&](index_t v) {
    if (!em.single_fan[v]) {  // a bow-tie: the fan list holds one fan only; light every face
      for (index_t k = m.vertex_face_offsets[v]; k < m.vertex_face_offsets[v + 1]; ++k) {
        const index_t f = m.vertex_faces[k];
        const int c = corner_of(m, f, v);
        emit_fan_face(f, c, 0, em.corner_angle[3 * f + c]);
      }
      return;
    }
    const index_t begin = em.fan_offsets[v], end = em.fan_offsets[v + 1];
    const double alpha = in_face[v] >= 0 ? em.fan_angle(v, in_face[v], in_angle[v]) : std::nan("");
    const bool known = !std::isnan(alpha);
    const double total = em.total_angle[v];
    const bool boundary = end > begin && em.fan_is_open(v);
    for (index_t k = begin; k < end; ++k) {
      const index_t f = em.fan_faces[k];
      const int c = corner_of(m, f, v);
      const double lo = em.fan_start[k], hi = lo + em.corner_angle[3 * f + c];
      if (!known) {
        emit_fan_face(f, c, 0, hi - lo);
        continue;
      }
      // Shadow intervals in fan angles: closed fans [α + π, α + Θ − π] (mod Θ); open fans
      // [α + π, Θ] and [0, α − π].
      double ranges[3][2];
      int nr = 0;
      if (boundary) {
        ranges[nr][0] = alpha + M_PI, ranges[nr][1] = total, ++nr;
        ranges[nr][0] = 0, ranges[nr][1] = alpha - M_PI, ++nr;
      } else {
        // The incoming direction is known up to the angle excess δ = Θ − 2π (measured through
        // the faces on one side or the other of the saddle), so the shadow is widened by δ.
        const double excess = std::max(total - 2 * M_PI, 0.0);
        for (int wrap = -1; wrap <= 1; ++wrap) {
          ranges[nr][0] = alpha + M_PI - excess + wrap * total;
          ranges[nr][1] = alpha + total - M_PI + excess + wrap * total;
          ++nr;
        }
      }
      for (int q = 0; q < nr; ++q) {
        const double a0 = std::max(lo, ranges[q][0]), a1 = std::min(hi, ranges[q][1]);
        if (a1 > a0 - 1e-9) emit_fan_face(f, c, a0 - lo, a1 - lo);
      }
    }
  };

  // Seeds: exact distances at the source faces' corners, then windows.
  for (const ExactSource& s : sources) {  // checked by exact_geodesics
    int corner = -1;
    for (int i = 0; i < 3; ++i)
      if (s.bary[i] > 1 - 1e-12) corner = i;
    if (corner >= 0) {
      relax(m.faces[3 * s.face + corner], 0.0, s.label);  // a vertex: its fan is emitted as a pseudo-source
      const index_t v = m.faces[3 * s.face + corner];
      if (!em.pseudo_source[v]) queue.push(0.0, ~static_cast<std::int64_t>(v));
    } else {
      const ExactGeodesicMesh::HalfEdge& he = em.half_edges[3 * s.face];
      const Vec2 p = s.bary[1] * Vec2{he.length, 0} + s.bary[2] * Vec2{he.cx, he.cy};
      const Vec2 corners[3] = {{0, 0}, {he.length, 0}, {he.cx, he.cy}};
      for (int i = 0; i < 3; ++i)
        relax(m.faces[3 * s.face + i], norm(corners[i] - p), s.label, s.face, angle_from(3 * s.face, i, p), 0.0, -1);
      emit_from_point(s.face, -1, s.bary, 0.0, s.label, -1);
    }
  }

  std::vector<char> is_target;
  std::size_t n_targets = 0;
  if (!options.targets.empty()) {
    is_target.assign(n, 0);
    for (index_t t : options.targets) {  // checked by exact_geodesics
      n_targets += !is_target[t];
      is_target[t] = 1;
    }
  }
  std::vector<double> fan_distance(n, kInf);  // the distance each pseudo-source fan was emitted at
  std::uint64_t pops = 0;

  seeding = false;
  // A parallel sweep: send what crossed over, take in what came (the received windows and news
  // join this thread's queue, lifted to its last key where they are below it).
  auto trade_mail = [&] {
    par->exchange.post(1 - me, out_windows, out_news);
    if (!par->exchange.collect(me, in_windows, in_news)) return;
    applying_news = true;
    for (const VertexNews& n : in_news) relax(n.v, n.value, n.label, n.face, n.angle, n.sigma, n.origin, n.xi);
    applying_news = false;
    for (const Window& w : in_windows) push_window(w);
    in_windows.clear(), in_news.clear();
  };
  std::uint32_t since_trade = 0;
  for (;;) {
    if (queue.empty()) {
      if (par == nullptr) break;
      trade_mail();
      if (!queue.empty()) continue;
      if (par->exchange.idle(me)) break;  // both threads done, or the other failed
      continue;
    }
    const auto [key, id] = queue.pop();
    if (par && (++since_trade & 63) == 0) {
      // Not too far ahead of the other thread: its windows may still prune ours.
      par->exchange.publish(me, key);
      trade_mail();
      while (par->exchange.ahead(me, key) && !par->exchange.aborted()) {
        std::this_thread::yield();
        trade_mail();
      }
      if (par->exchange.aborted()) break;
    }
#if defined(__GNUC__)
    // The next window's record is a likely cache miss (the pool is reused in no order): start
    // loading it while this one is processed.
    if (const std::int64_t* next = queue.likely_next(); next && *next >= 0) __builtin_prefetch(&pool[*next]);
#endif
    if (!is_target.empty() && (n_targets <= 8 || (++pops & 255) == 0)) {
      // Every target is final once the queue's minimum passes its distance.
      bool done = true;
      for (index_t t : options.targets)
        if (d[t] > key - quantum - xi_max) { done = false; break; }
      if (done) break;
    }
    if (id < 0) {  // a vertex event: emit the pseudo-source fan if d(v) did not change since
      const index_t v = static_cast<index_t>(~id);
      if (key != d[v] || !(d[v] < fan_distance[v])) continue;
      fan_distance[v] = d[v];
      // Straight paths along the edges at v (the direction back to v is recorded at u).
      for (index_t k = m.vertex_face_offsets[v]; k < m.vertex_face_offsets[v + 1]; ++k) {
        const index_t f = m.vertex_faces[k];
        if (!mine(f)) continue;
        const int c = corner_of(m, f, v);
        const index_t hb = 3 * f + c, hc = 3 * f + (c + 2) % 3;  // v -> B and C -> v
        const index_t ub = m.faces[3 * f + (c + 1) % 3], uc = m.faces[3 * f + (c + 2) % 3];
        // At B the edge back to v leaves B's frame (B -> C) at B's corner angle; at C it is C -> v: angle 0.
        relax(ub, d[v] + em.half_edges[hb].length, r.label[v], f, em.corner_angle[3 * f + (c + 1) % 3], d[v], v,
              vertex_xi(v));
        relax(uc, d[v] + em.half_edges[hc].length, r.label[v], f, 0.0, d[v], v, vertex_xi(v));
      }
      emit_fan(v);
      continue;
    }
    if (approximate && !alive[id]) {  // merged into another window
      free_ids.push_back(id);
      continue;
    }
    Window w = pool[id];
    if (approximate) unlink(id);
    free_ids.push_back(id);
    if (key - quantum - xi_max > R) break;
    // The endpoints or targets improved since the push. (A window waits little: without targets
    // the vertex filter cut 1 in 2,000 here, not worth its two square roots.)
    if (!bound_targets.empty() && (dominated(w) || useless_for_targets(w, key))) continue;
    if (!trim_by_recent(w)) continue;
    remember(w);
    if (++r.windows > max_windows)
      throw std::runtime_error("exact geodesics: window limit reached (numerical trouble?)");
    const ExactGeodesicMesh::HalfEdge& he = em.half_edges[w.half_edge];
    const double l = he.length;
    const Vec2 A{0, 0}, B{l, 0}, C{he.cx, he.cy};
    const index_t va = vertex_of(w.half_edge, 0), vb = vertex_of(w.half_edge, 1), vc = vertex_of(w.half_edge, 2);
    // Endpoint vertices lit by the window.
    const index_t g = w.half_edge / 3;
    if (w.b0 <= tol * l)
      relax_with(va, w.sigma + norm(A - w.s), w.label, g, [&] { return angle_from(w.half_edge, 0, w.s); }, w.sigma, w.origin,
                 w.xi);
    if (w.b1 >= l * (1 - tol))
      relax_with(vb, w.sigma + norm(B - w.s), w.label, g, [&] { return angle_from(w.half_edge, 1, w.s); }, w.sigma, w.origin,
                 w.xi);
    // A zero-area face is a slit along A–B: light passes straight onto its two short sides when
    // the apex lies between A and B; a folded one (apex beyond) is not crossed.
    if (he.degenerate() && !(he.cx > 0 && he.cx < l)) continue;
    // The apex: straight through the interval, or bent at its nearer end (both real paths).
    const double xc = w.s.x + (C.x - w.s.x) * (-w.s.y) / (C.y - w.s.y);
    const double geometric = w.sigma + norm(C - w.s);
    if (xc >= w.b0 && xc <= w.b1) {
      relax_with(vc, geometric, w.label, g, [&] { return angle_from(w.half_edge, 2, w.s); }, w.sigma, w.origin, w.xi);
    } else {
      const Vec2 p{xc < w.b0 ? w.b0 : w.b1, 0};
      // A path bent at p. At a window end on the edge's vertex it bends there (that vertex is the
      // path's last bend); elsewhere it is only the final answer when it ties a straight one, so it
      // is traced back as straight through p to the window's source.
      const bool at_a = p.x <= tol * l, at_b = p.x >= l * (1 - tol);
      const index_t bend = at_a ? va : at_b ? vb : w.origin;
      const double bend_sigma = at_a || at_b ? w.sigma + norm(p - w.s) : w.sigma;
      relax_with(vc, w.sigma + norm(p - w.s) + norm(C - p), w.label, g, [&] { return angle_from(w.half_edge, 2, p); },
                 bend_sigma, bend, w.xi);
    }
    // "One angle" rule: rays entering on the far side of the best path to C, and leaving on
    // this side of it, cross that path and are dominated beyond the crossing.
    double left_hi = std::min(w.b1, xc), right_lo = std::max(w.b0, xc);
    // Approximate mode: a merged window's straight line to C is not a real path, but the real
    // path bent where that line crosses the edge is at most ξ longer, so it sets the best at its
    // value + ξ (merged windows alone set none before: the rule then went idle at small ε).
    EdgeState& edge = scratch.state[record(w.half_edge)];  // touched by remember(w)
    const double best = edge.has_apex ? edge.apex_best : kInf;
    if (geometric >= best * (1 + 1e-12) + tol * em.scale) {
      left_hi = std::min(left_hi, edge.apex_point);
      right_lo = std::max(right_lo, edge.apex_point);
    } else if (xc >= w.b0 && xc <= w.b1 && geometric + w.xi < best) {
      edge.apex_best = geometric + w.xi;
      edge.apex_point = xc;
      edge.has_apex = 1;
    }
    // Children on A–C (rays entering at [b0, left_hi]) and C–B (rays entering at [right_lo, b1]).
    for (int side = 0; side < 2; ++side) {
      const double lo = side == 0 ? w.b0 : right_lo, hi = side == 0 ? left_hi : w.b1;
      if (!(hi - lo > tol * l)) continue;
      // Side 0: G's half-edge C -> A is slot (i + 2); its twin runs A -> C. Side 1: B -> C is slot
      // (i + 1); its twin runs C -> B.
      const index_t h = w.half_edge;
      const index_t g_slot = h - h % 3 + (h % 3 + (side == 0 ? 2 : 1)) % 3;
      const index_t t = em.half_edges[g_slot].twin;
      if (t < 0) continue;  // boundary: the light leaves the surface
      const Vec2 P = side == 0 ? A : C, Q = side == 0 ? C : B;  // the twin runs P -> Q
      double t0 = ray_hit(w.s, lo, P, Q), t1 = ray_hit(w.s, hi, P, Q);
      if (!std::isfinite(t0) || !std::isfinite(t1)) continue;
      t0 = std::min(std::max(t0, 0.0), 1.0);
      t1 = std::min(std::max(t1, 0.0), 1.0);
      const double lt = em.half_edges[t].length;
      // Rigid motion into the twin's frame: origin P, x along P -> Q, our face at y < 0.
      const Vec2 u = (1.0 / em.half_edges[g_slot].length) * (Q - P);
      // Our face lies below the twin's edge; the source is on our side of it (the rays cross the
      // side once, leaving our face), which also settles zero-area faces.
      const Vec2 rel = w.s - P;
      const Vec2 third = side == 0 ? B : A;
      const double side_of_third = cross(u, third - P);
      const double sg = (he.degenerate() ? cross(u, rel) > 0 : side_of_third > 0) ? -1.0 : 1.0;
      Vec2 s{dot(rel, u), sg * cross(u, rel)};
      if (s.y > 0) s.y = 0;  // round-off: the source is never on the entered side
      Window child{t, std::min(t0, t1) * lt, std::max(t0, t1) * lt, s, w.sigma, w.label, w.origin, w.xi};
      push_window(child);
    }
  }
  for (index_t v = 0; v < n; ++v)
    if (d[v] > R) d[v] = kInf, r.label[v] = -1;
  return r;
}

// How far (in mean edge lengths) one thread of a parallel sweep may run ahead of the other.
// (Measured on the macaque: 2–4 keep the windows within 1–3 % of one thread's; 16 adds 25 %.)
constexpr double kLagEdges = 4;

ExactResult parallel_sweep(const ExactGeodesicMesh& em, const std::vector<ExactSource>& sources,
                           const ExactOptions& options) {
  const MeshConnectivity& m = em.mesh;
  const ExactSource& first = sources.front();
  double point[3] = {0, 0, 0};
  for (int i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) point[k] += first.bary[i] * options.positions[3 * static_cast<std::size_t>(m.faces[3 * first.face + i]) + k];
  ParallelSweep par{split_faces_around(m, options.positions, point, m.face_component[first.face]), std::vector<std::uint8_t>(m.n_vertices, 0),
                    std::vector<index_t>(m.n_faces), {0, 0}, FrontExchange<Window, VertexNews>(kLagEdges * em.scale)};
  for (index_t f = 0; f < m.n_faces; ++f) {
    par.rank[f] = par.owned[par.owner[f]]++;
    for (int i = 0; i < 3; ++i) par.sides[m.faces[3 * f + i]] |= static_cast<std::uint8_t>(1u << par.owner[f]);
  }
  ExactResult part[2];
  std::exception_ptr error[2];
  auto run = [&](int t) {
    try {
      part[t] = sweep(em, sources, options, &par, t);
    } catch (...) {
      error[t] = std::current_exception();
      par.exchange.abort();
    }
  };
  std::thread helper;
  try {
    helper = std::thread(run, 1);
  } catch (const std::system_error&) {  // no second thread to be had: one does it all
    return sweep(em, sources, options, nullptr, 0);
  }
  run(0);
  helper.join();
  for (const std::exception_ptr& e : error)
    if (e) std::rethrow_exception(e);
  // Each vertex takes the better of the two threads' paths.
  ExactResult& r = part[0];
  const ExactResult& o = part[1];
  for (index_t v = 0; v < m.n_vertices; ++v)
    if (o.distance[v] < r.distance[v]) {
      r.distance[v] = o.distance[v], r.label[v] = o.label[v];
      r.in_face[v] = o.in_face[v], r.in_angle[v] = o.in_angle[v];
      r.in_sigma[v] = o.in_sigma[v], r.in_origin[v] = o.in_origin[v];
    }
  r.windows += o.windows;
  r.merges += o.merges;
  r.threads = 2;
  r.max_queue = std::max(r.max_queue, o.max_queue);
  return r;
}

// A sweep in the inner numbering.
ExactResult inner_sweep(const ExactGeodesicMesh& em, const std::vector<ExactSource>& sources, const ExactOptions& options) {
  // Two threads serve full sweeps only: stopping at targets or a distance needs the global queue
  // minimum. (Window merging works per thread: the windows waiting on an edge are its owner's.)
  const bool full_sweep = options.targets.empty() && !(options.max_distance < kInf);
  if (options.threads >= 2 && full_sweep && !sources.empty() && options.positions != nullptr)
    return parallel_sweep(em, sources, options);
  return sweep(em, sources, options, nullptr, 0);
}

template <class T>
void to_caller_order(std::vector<T>& values, const std::vector<index_t>& vertex_user) {
  std::vector<T> out(values.size());
  for (std::size_t k = 0; k < values.size(); ++k) out[vertex_user[k]] = values[k];
  values.swap(out);
}

}  // namespace

ExactResult exact_geodesics(const ExactGeodesicMesh& em, const std::vector<ExactSource>& sources,
                            const ExactOptions& options) {
  const index_t n = em.mesh.n_vertices;
  for (const ExactSource& s : sources) {
    GEODESIA_REQUIRE(s.face >= 0 && s.face < em.mesh.n_faces, "source face " << s.face << " is out of range");
    for (double b : s.bary) GEODESIA_REQUIRE(std::isfinite(b) && b >= -1e-12, "source barycentric is invalid");
  }
  for (index_t t : options.targets) GEODESIA_REQUIRE(t >= 0 && t < n, "target " << t << " is out of range");
  if (em.vertex_user.empty()) return inner_sweep(em, sources, options);
  // Into the inner numbering (corner order is kept: barycentric coordinates carry over) ...
  std::vector<ExactSource> inner_sources = sources;
  for (ExactSource& s : inner_sources) s.face = em.face_inner[s.face];
  ExactOptions inner_options = options;
  for (index_t& t : inner_options.targets) t = em.vertex_inner[t];
  std::vector<double> positions;
  if (options.positions != nullptr) {
    positions.resize(3 * static_cast<std::size_t>(n));
    for (index_t k = 0; k < n; ++k)
      for (int i = 0; i < 3; ++i) positions[3 * k + i] = options.positions[3 * static_cast<std::size_t>(em.vertex_user[k]) + i];
    inner_options.positions = positions.data();
  }
  ExactResult r = inner_sweep(em, inner_sources, inner_options);
  // ... and back (arrival angles are per face corner: unchanged).
  for (index_t& f : r.in_face) f = f < 0 ? f : em.face_user[f];
  for (index_t& o : r.in_origin) o = o < 0 ? o : em.vertex_user[o];
  to_caller_order(r.distance, em.vertex_user);
  to_caller_order(r.label, em.vertex_user);
  to_caller_order(r.in_face, em.vertex_user);
  to_caller_order(r.in_angle, em.vertex_user);
  to_caller_order(r.in_sigma, em.vertex_user);
  to_caller_order(r.in_origin, em.vertex_user);
  return r;
}

}  // namespace geodesia
