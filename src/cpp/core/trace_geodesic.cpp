#include "trace_geodesic.h"

#include <array>
#include <cmath>
#include <limits>

#include "require.h"

namespace geodesia {
namespace {

using V3 = std::array<double, 3>;
inline V3 sub(const V3& a, const V3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline V3 add(const V3& a, const V3& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline V3 mul(double s, const V3& a) { return {s * a[0], s * a[1], s * a[2]}; }
inline double dot(const V3& a, const V3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline V3 cross(const V3& a, const V3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double norm(const V3& a) { return std::sqrt(dot(a, a)); }

struct Tracer {
  const MeshConnectivity& m;
  const double* v;
  V3 pos(index_t i) const { return {v[3 * i], v[3 * i + 1], v[3 * i + 2]}; }
  V3 corner(index_t f, int k) const { return pos(m.faces[3 * f + k]); }
  V3 normal(index_t f) const {
    const V3 n = cross(sub(corner(f, 1), corner(f, 0)), sub(corner(f, 2), corner(f, 0)));
    const double l = norm(n);
    return l > 0 ? mul(1 / l, n) : V3{0, 0, 0};
  }
  V3 point(const TraceStep& s) const {
    V3 p{0, 0, 0};
    for (int k = 0; k < 3; ++k) p = add(p, mul(s.bary[k], corner(s.face, k)));
    return p;
  }
  // The other face on edge (a, b), or -1 (boundary or non-manifold).
  index_t across(index_t f, index_t a, index_t b) const {
    for (int k = 0; k < 3; ++k) {
      const index_t e = m.face_edges[3 * f + k];
      const index_t x = m.edges[2 * e], y = m.edges[2 * e + 1];
      if (!((x == a && y == b) || (x == b && y == a))) continue;
      if (m.edge_face_offsets[e + 1] - m.edge_face_offsets[e] != 2) return -1;
      const index_t f0 = m.edge_faces[m.edge_face_offsets[e]], f1 = m.edge_faces[m.edge_face_offsets[e] + 1];
      return f0 == f ? f1 : f0;
    }
    return -1;
  }
  // Rotate direction d (in f's plane) about the shared edge (a, b) into g's plane.
  V3 unfold(const V3& d, index_t f, index_t g, index_t a, index_t b) const {
    V3 axis = sub(pos(b), pos(a));
    axis = mul(1 / norm(axis), axis);
    const V3 nf = normal(f), ng = normal(g);
    // Components along the edge and across it (in-plane perpendicular, pointing away from f's interior).
    const V3 perp_f = cross(nf, axis), perp_g = cross(ng, axis);
    return add(mul(dot(d, axis), axis), mul(dot(d, perp_f), perp_g));
  }
};

}  // namespace

index_t vertex_start_face(const MeshConnectivity& m, const double* vertices, index_t v, const double direction[3]) {
  GEODESIA_REQUIRE(v >= 0 && v < m.n_vertices, "vertex " << v << " is out of range");
  Tracer t{m, vertices};
  const V3 dir{direction[0], direction[1], direction[2]};
  index_t best = -1;
  double best_score = -std::numeric_limits<double>::infinity();
  for (index_t k = m.vertex_face_offsets[v]; k < m.vertex_face_offsets[v + 1]; ++k) {
    const index_t f = m.vertex_faces[k];
    const int c = corner_of(m, f, v);
    const V3 p = t.pos(v), a = sub(t.corner(f, (c + 1) % 3), p), b = sub(t.corner(f, (c + 2) % 3), p);
    const V3 n = t.normal(f);
    const V3 d = sub(dir, mul(dot(dir, n), n));
    // d = α a + β b in the face plane (2x2 normal equations); inside the wedge when α, β ≥ 0.
    const double aa = dot(a, a), ab = dot(a, b), bb = dot(b, b), ad = dot(a, d), bd = dot(b, d);
    const double det = aa * bb - ab * ab;
    if (!(det > 0)) continue;
    const double alpha = (bb * ad - ab * bd) / det, beta = (aa * bd - ab * ad) / det;
    const double score = std::min(alpha, beta);
    if (score > best_score) best_score = score, best = f;
  }
  return best;
}

TraceOutput trace_geodesic(const MeshConnectivity& m, const double* vertices, const TraceStep& start,
                           const double direction[3], const TraceOptions& o) {
  GEODESIA_REQUIRE(start.face >= 0 && start.face < m.n_faces, "start face " << start.face << " is out of range");
  GEODESIA_REQUIRE(std::isfinite(o.length) && o.length >= 0, "length must be >= 0");
  Tracer t{m, vertices};
  TraceOutput out;
  TraceStep cur = start;
  out.points.push_back(cur);
  V3 d{direction[0], direction[1], direction[2]};
  {
    const V3 n = t.normal(cur.face);
    d = sub(d, mul(dot(d, n), n));
    const double l = norm(d);
    GEODESIA_REQUIRE(l > 0 && std::isfinite(l), "direction is zero or lies along the start face's normal");
    d = mul(1 / l, d);
  }
  double remaining = o.length;
  const std::int64_t max_steps = o.max_steps > 0 ? o.max_steps : 8 * (std::int64_t(m.n_faces) + 10);
  const double eps = 1e-12;
  for (std::int64_t step = 0; step < max_steps && remaining > 0; ++step) {
    const index_t f = cur.face;
    const V3 p = t.point(cur);
    const V3 n = t.normal(f);
    // Barycentric rates of the motion p + s d: db_i = ∇φ_i · d.
    const V3 c0 = t.corner(f, 0), c1 = t.corner(f, 1), c2 = t.corner(f, 2);
    const V3 area2 = cross(sub(c1, c0), sub(c2, c0));
    const double a2 = dot(area2, n);
    if (!(a2 > 0)) break;  // a degenerate face: stop where we are
    const V3 cs[3] = {c0, c1, c2};
    double rate[3];
    for (int k = 0; k < 3; ++k) {
      const V3 e = sub(cs[(k + 2) % 3], cs[(k + 1) % 3]);  // opposite edge, CCW
      rate[k] = dot(cross(n, e), d) / a2;
    }
    double s_exit = std::numeric_limits<double>::infinity();
    int exit = -1;
    for (int k = 0; k < 3; ++k)
      if (rate[k] < -1e-15 && cur.bary[k] > eps) {
        const double s = cur.bary[k] / -rate[k];
        if (s < s_exit) s_exit = s, exit = k;
      }
    if (exit < 0) break;  // cannot move (numerical corner case)
    if (s_exit >= remaining) {  // ends inside this face
      for (int k = 0; k < 3; ++k) cur.bary[k] = std::max(0.0, cur.bary[k] + remaining * rate[k]);
      const double sum = cur.bary[0] + cur.bary[1] + cur.bary[2];
      for (double& b : cur.bary) b /= sum;
      out.length += remaining;
      remaining = 0;
      out.points.push_back(cur);
      break;
    }
    // Move to the exit edge.
    for (int k = 0; k < 3; ++k) cur.bary[k] = std::max(0.0, cur.bary[k] + s_exit * rate[k]);
    cur.bary[exit] = 0;
    {
      const double sum = cur.bary[0] + cur.bary[1] + cur.bary[2];
      for (double& b : cur.bary) b /= sum;
    }
    out.length += s_exit;
    remaining -= s_exit;
    out.points.push_back(cur);
    const int ka = (exit + 1) % 3, kb = (exit + 2) % 3;
    const index_t va = m.faces[3 * f + ka], vb = m.faces[3 * f + kb];
    const bool at_a = cur.bary[ka] > 1 - 1e-9, at_b = cur.bary[kb] > 1 - 1e-9;
    if (at_a || at_b) {
      // Through a vertex: leave with equal angles on both sides (Polthier–Schmies).
      const index_t vtx = at_a ? va : vb;
      const index_t begin = m.vertex_face_offsets[vtx], end = m.vertex_face_offsets[vtx + 1];
      bool boundary = false;
      for (index_t k = m.vertex_offsets[vtx]; k < m.vertex_offsets[vtx + 1]; ++k) {
        const index_t e = m.vertex_neighbor_edges[k];
        if (m.edge_face_offsets[e + 1] - m.edge_face_offsets[e] != 2) boundary = true;
      }
      if (boundary || end - begin < 1) {
        out.hit_boundary = true;
        break;
      }
      // Walk counter-clockwise around vtx from the reversed incoming direction, in face f.
      const V3 back = mul(-1, d);
      double total = 0;
      for (index_t k = begin; k < end; ++k) {
        const index_t g = m.vertex_faces[k];
        const int c = corner_of(m, g, vtx);
        const V3 e1 = sub(t.corner(g, (c + 1) % 3), t.pos(vtx)), e2 = sub(t.corner(g, (c + 2) % 3), t.pos(vtx));
        total += std::atan2(norm(cross(e1, e2)), dot(e1, e2));
      }
      // Angle of `back` from f's edge (vtx -> next corner) inside f (may lie outside f's wedge).
      index_t g = f;
      int c = corner_of(m, g, vtx);
      V3 e1 = sub(t.corner(g, (c + 1) % 3), t.pos(vtx));
      const V3 ng = t.normal(g);
      double phi = std::atan2(dot(cross(e1, back), ng), dot(e1, back));  // CCW from e1
      // Target: half the total angle past `back`, counter-clockwise.
      double target = phi + 0.5 * total;
      // Find the face whose wedge [0, θ_g] (CCW from its edge vtx -> next) contains the target.
      index_t guard = 0;
      while (guard++ < 4 * (end - begin) + 4) {
        const V3 a = sub(t.corner(g, (c + 1) % 3), t.pos(vtx)), b = sub(t.corner(g, (c + 2) % 3), t.pos(vtx));
        const double theta = std::atan2(norm(cross(a, b)), dot(a, b));
        if (target < -1e-12) break;  // numerical: should not happen after normalisation
        if (target <= theta + 1e-12) {
          // Direction at angle `target` from a, inside g.
          const V3 ua = mul(1 / norm(a), a), ngg = t.normal(g);
          const V3 perp = cross(ngg, ua);
          d = add(mul(std::cos(target), ua), mul(std::sin(target), perp));
          break;
        }
        target -= theta;
        // Next face counter-clockwise: across the edge (vtx, corner c + 2).
        const index_t w = m.faces[3 * g + (c + 2) % 3];
        const index_t h = t.across(g, vtx, w);
        if (h < 0) { out.hit_boundary = true; break; }
        g = h;
        c = corner_of(m, g, vtx);
      }
      if (out.hit_boundary) break;
      cur = TraceStep{g, {0, 0, 0}};
      cur.bary[c] = 1;
      continue;
    }
    const index_t g = t.across(f, va, vb);
    if (g < 0) {
      out.hit_boundary = true;
      break;
    }
    d = t.unfold(d, f, g, va, vb);
    const double l = norm(d);
    d = mul(1 / l, d);
    TraceStep next{g, {0, 0, 0}};
    next.bary[corner_of(m, g, va)] = cur.bary[ka];
    next.bary[corner_of(m, g, vb)] = cur.bary[kb];
    cur = next;
  }
  for (int k = 0; k < 3; ++k) out.end_direction[k] = d[k];
  return out;
}

}  // namespace geodesia
