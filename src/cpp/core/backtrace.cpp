#include "backtrace.h"

#include <array>
#include <cmath>
#include <limits>

#include "require.h"

namespace geodesia {
namespace {

using Vec3 = std::array<double, 3>;
inline Vec3 sub(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}

class Tracer {
 public:
  Tracer(const MeshConnectivity& m, const double* v, const double* u) : m_(m), v_(v), u_(u) {}

  Vec3 position(index_t vertex) const { return {v_[3 * vertex], v_[3 * vertex + 1], v_[3 * vertex + 2]}; }
  const index_t* corners(index_t f) const { return &m_.faces[3 * f]; }

  // Gradients of the three hat functions of face f (3D, in the face's plane); false if degenerate.
  bool hat_gradients(index_t f, Vec3 g[3]) const {
    const index_t* c = corners(f);
    const Vec3 p0 = position(c[0]), p1 = position(c[1]), p2 = position(c[2]);
    const Vec3 n = cross(sub(p1, p0), sub(p2, p0));
    const double nn = dot(n, n);
    if (!(nn > 0)) return false;
    const Vec3 e[3] = {sub(p2, p1), sub(p0, p2), sub(p1, p0)};  // edge opposite corner i, CCW
    for (int i = 0; i < 3; ++i) {
      const Vec3 r = cross(n, e[i]);
      g[i] = {r[0] / nn, r[1] / nn, r[2] / nn};
    }
    return true;
  }

  // Descent direction −∇u in face f and its barycentric rates; returns |∇u| (0 if none).
  double descent(index_t f, double rate[3], Vec3* dir_out = nullptr) const {
    Vec3 g[3];
    if (!hat_gradients(f, g)) return 0;
    const index_t* c = corners(f);
    Vec3 grad{0, 0, 0};
    for (int i = 0; i < 3; ++i)
      for (int k = 0; k < 3; ++k) grad[k] += u_[c[i]] * g[i][k];
    const Vec3 dir{-grad[0], -grad[1], -grad[2]};
    for (int i = 0; i < 3; ++i) rate[i] = dot(g[i], dir);
    if (dir_out) *dir_out = dir;
    return std::sqrt(dot(grad, grad));
  }

  double value(const TracePoint& p) const {
    const index_t* c = corners(p.face);
    return p.bary[0] * u_[c[0]] + p.bary[1] * u_[c[1]] + p.bary[2] * u_[c[2]];
  }

  const MeshConnectivity& m_;
  const double* v_;
  const double* u_;
};

TracePoint vertex_point(const MeshConnectivity& m, index_t v) {
  const index_t f = m.vertex_faces[m.vertex_face_offsets[v]];
  TracePoint p{f, {0, 0, 0}};
  for (int i = 0; i < 3; ++i)
    if (m.faces[3 * f + i] == v) p.bary[i] = 1;
  return p;
}

// The same point expressed in face g (it lies on the edge shared with its face).
TracePoint to_face(const MeshConnectivity& m, const TracePoint& p, index_t g) {
  TracePoint q{g, {0, 0, 0}};
  for (int i = 0; i < 3; ++i) {
    if (p.bary[i] == 0) continue;
    const int j = corner_of(m, g, m.faces[3 * p.face + i]);
    if (j >= 0) q.bary[j] = p.bary[i];
  }
  const double s = q.bary[0] + q.bary[1] + q.bary[2];
  for (double& b : q.bary) b /= s;
  return q;
}

}  // namespace

BacktraceResult backtrace(const MeshConnectivity& m, const double* vertices, const double* field,
                          const TracePoint& start, const BacktraceOptions& options) {
  GEODESIA_REQUIRE(start.face >= 0 && start.face < m.n_faces, "start face " << start.face << " is out of range");
  GEODESIA_REQUIRE(options.source_vertex.empty() || options.source_vertex.size() == static_cast<std::size_t>(m.n_vertices),
                   "source_vertex must have one entry per vertex");
  GEODESIA_REQUIRE(options.source_faces.size() == options.source_points.size(), "source faces and points differ in length");
  for (index_t f : options.source_faces) GEODESIA_REQUIRE(f >= 0 && f < m.n_faces, "source face " << f << " is out of range");
  Tracer t(m, vertices, field);
  BacktraceResult r;
  const std::int64_t max_steps = options.max_steps > 0 ? options.max_steps : 4 * (std::int64_t(m.n_faces) + m.n_vertices);
  auto is_source = [&](index_t v) { return !options.source_vertex.empty() && options.source_vertex[v]; };
  auto source_in_face = [&](index_t f) -> int {
    for (std::size_t k = 0; k < options.source_faces.size(); ++k)
      if (options.source_faces[k] == f) return static_cast<int>(k);
    return -1;
  };

  TracePoint p = start;
  r.points.push_back(p);
  const double eps = 1e-12;
  for (std::int64_t step = 0; step < max_steps; ++step) {
    // Where are we: at a vertex (one barycentric ≈ 1), on an edge (one ≈ 0), or inside?
    int at_corner = -1, zero = -1, n_zero = 0;
    for (int i = 0; i < 3; ++i) {
      if (p.bary[i] > 1 - eps) at_corner = i;
      if (p.bary[i] < eps) zero = i, ++n_zero;
    }
    if (n_zero >= 2) for (int i = 0; i < 3; ++i) if (p.bary[i] >= eps) at_corner = i;
    if (at_corner >= 0) {
      const index_t v = m.faces[3 * p.face + at_corner];
      if (is_source(v)) {
        r.reached = true;
        return r;
      }
      // A face-point source in a face around v: go straight to it.
      for (index_t k = m.vertex_face_offsets[v]; k < m.vertex_face_offsets[v + 1]; ++k) {
        const int s = source_in_face(m.vertex_faces[k]);
        if (s >= 0) {
          r.points.push_back(options.source_points[s]);
          r.reached = true;
          return r;
        }
      }
      // Steepest descent from v: into a face, or along an edge.
      double best_rate = 0;
      index_t best_face = -1, best_vertex = -1;
      for (index_t k = m.vertex_face_offsets[v]; k < m.vertex_face_offsets[v + 1]; ++k) {
        const index_t f = m.vertex_faces[k];
        double rate[3];
        const double slope = t.descent(f, rate);
        const int i = corner_of(m, f, v);
        if (slope > best_rate && rate[(i + 1) % 3] > 0 && rate[(i + 2) % 3] > 0) best_rate = slope, best_face = f, best_vertex = -1;
      }
      for (index_t k = m.vertex_offsets[v]; k < m.vertex_offsets[v + 1]; ++k) {
        const index_t w = m.vertex_neighbors[k];
        const double len = std::sqrt(dot(sub(t.position(w), t.position(v)), sub(t.position(w), t.position(v))));
        if (!(len > 0) || !std::isfinite(field[w])) continue;
        const double slope = (field[v] - field[w]) / len;
        if (slope > best_rate) best_rate = slope, best_vertex = w, best_face = -1;
      }
      if (best_vertex >= 0) {
        p = vertex_point(m, best_vertex);
        r.points.push_back(p);
        continue;
      }
      if (best_face < 0) return r;  // a local minimum that is not a source
      p = TracePoint{best_face, {0, 0, 0}};
      p.bary[corner_of(m, best_face, v)] = 1;
      // Walk inside best_face from its corner v.
    } else {
      const int s = source_in_face(p.face);
      if (s >= 0) {
        r.points.push_back(options.source_points[s]);
        r.reached = true;
        return r;
      }
    }
    // Inside face p.face (possibly on its boundary): follow −∇u until it leaves.
    double rate[3];
    if (t.descent(p.face, rate) <= 0) return r;
    if (zero >= 0 && at_corner < 0 && rate[zero] < 0) {
      // On an edge with the descent pointing out of this face: cross, or slide along the edge.
      const index_t e = m.face_edges[3 * p.face + (zero + 1) % 3];
      index_t next = -1;
      for (index_t k = m.edge_face_offsets[e]; k < m.edge_face_offsets[e + 1]; ++k) {
        const index_t g = m.edge_faces[k];
        if (g == p.face) continue;
        double rg[3];
        const TracePoint q = to_face(m, p, g);
        if (t.descent(g, rg) <= 0) continue;
        int zg = 0;
        for (int i = 0; i < 3; ++i) if (q.bary[i] < eps) zg = i;
        if (rg[zg] > 0) { next = g; break; }
      }
      if (next >= 0) {
        p = to_face(m, p, next);
        continue;
      }
      // Both sides push onto the edge (or it is a boundary): go to its lower endpoint.
      const index_t a = m.faces[3 * p.face + (zero + 1) % 3], b = m.faces[3 * p.face + (zero + 2) % 3];
      const index_t lower = field[a] <= field[b] ? a : b;
      p = vertex_point(m, lower);
      r.points.push_back(p);
      continue;
    }
    // Exit parameter: the first barycentric coordinate to reach 0.
    double t_exit = std::numeric_limits<double>::infinity();
    int exit = -1;
    for (int i = 0; i < 3; ++i)
      if (rate[i] < 0) {
        const double ti = p.bary[i] / -rate[i];
        if (ti < t_exit) t_exit = ti, exit = i;
      }
    if (exit < 0 || !std::isfinite(t_exit)) return r;
    TracePoint q = p;
    for (int i = 0; i < 3; ++i) q.bary[i] = std::max(0.0, p.bary[i] + t_exit * rate[i]);
    q.bary[exit] = 0;
    const double s = q.bary[0] + q.bary[1] + q.bary[2];
    for (double& b : q.bary) b /= s;
    if (!(t.value(q) < t.value(p))) {  // no progress: fall back to the lowest corner
      index_t lowest = m.faces[3 * p.face];
      for (int i = 1; i < 3; ++i) if (field[m.faces[3 * p.face + i]] < field[lowest]) lowest = m.faces[3 * p.face + i];
      p = vertex_point(m, lowest);
      r.points.push_back(p);
      continue;
    }
    p = q;
    r.points.push_back(p);
    // Continue into the neighbouring face across the exit edge (unless we are at a corner now).
    int n_small = 0;
    for (double b : p.bary) n_small += b < eps;
    if (n_small >= 2) continue;
    const index_t e = m.face_edges[3 * p.face + (exit + 1) % 3];
    index_t next = -1;
    for (index_t k = m.edge_face_offsets[e]; k < m.edge_face_offsets[e + 1]; ++k) {
      const index_t g = m.edge_faces[k];
      if (g == p.face) continue;
      double rg[3];
      const TracePoint qq = to_face(m, p, g);
      if (t.descent(g, rg) <= 0) continue;
      int zg = 0;
      for (int i = 0; i < 3; ++i) if (qq.bary[i] < eps) zg = i;
      if (rg[zg] > 0) { next = g; break; }
    }
    if (next >= 0) {
      p = to_face(m, p, next);
    } else {
      const index_t a = m.faces[3 * p.face + (exit + 1) % 3], b = m.faces[3 * p.face + (exit + 2) % 3];
      p = vertex_point(m, field[a] <= field[b] ? a : b);
      r.points.push_back(p);
    }
  }
  return r;
}

}  // namespace geodesia
