#include "exact_path.h"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <utility>

#include "require.h"

namespace geodesia {

namespace {

constexpr double kPi = 3.14159265358979323846;

// Walks around vertices in the exact solver's fan frames (angles counter-clockwise from the
// fan's first edge) and turns those angles into (face, angle inside the face). In the solver's
// inner numbering.
struct FanFrames {
  const ExactGeodesicMesh& em;
  const MeshConnectivity& m;

  // The fan angle of the edge v -> w (-1 when w is not a neighbour in v's fan).
  double edge_angle(index_t v, index_t w) const {
    for (index_t k = em.fan_offsets[v]; k < em.fan_offsets[v + 1]; ++k) {
      const index_t f = em.fan_faces[k];
      const int c = corner_of(m, f, v);
      if (m.faces[3 * f + (c + 1) % 3] == w) return em.fan_start[k];
      if (m.faces[3 * f + (c + 2) % 3] == w) return em.fan_start[k] + em.corner_angle[3 * f + c];
    }
    return -1;
  }
  // (face, angle inside it) of fan angle alpha at v. Closed fans wrap around; open fans clamp
  // (atan2 may report a direction along the boundary as -pi instead of pi).
  std::pair<index_t, double> face_of(index_t v, double alpha) const {
    const double total = em.total_angle[v];
    if (!em.fan_is_open(v)) {
      alpha = std::fmod(std::fmod(alpha, total) + total, total);
    } else {
      if (alpha < -1e-9) alpha += 2 * kPi;
      if (alpha > total + 1e-9) alpha -= 2 * kPi;
      alpha = std::min(std::max(alpha, 0.0), total);
    }
    const index_t begin = em.fan_offsets[v], end = em.fan_offsets[v + 1];
    for (index_t k = begin; k < end; ++k) {
      const index_t h = em.fan_faces[k];
      const double lo = em.fan_start[k], hi = lo + em.corner_angle[3 * h + corner_of(m, h, v)];
      if (alpha >= lo - 1e-12 && alpha <= hi + 1e-12) return {h, std::min(std::max(alpha - lo, 0.0), hi - lo)};
    }
    const index_t last = em.fan_faces[end - 1];
    return {last, em.corner_angle[3 * last + corner_of(m, last, v)]};
  }
};

double distance3(const double* vertices, index_t a, index_t b) {
  double s = 0;
  for (int i = 0; i < 3; ++i) s += (vertices[3 * a + i] - vertices[3 * b + i]) * (vertices[3 * a + i] - vertices[3 * b + i]);
  return std::sqrt(s);
}

}  // namespace

std::vector<TraceStep> exact_path(const ExactGeodesicMesh& em, const double* vertices, const double* distance,
                                  const index_t* in_face, const double* in_angle, const double* in_sigma,
                                  const index_t* in_origin, index_t target) {
  // The walk is in the caller's numbering (it traces on the caller's connectivity); the solver's
  // per-vertex and per-face records are read through its inner numbering.
  const MeshConnectivity& m = em.user;
  GEODESIA_REQUIRE(target >= 0 && target < m.n_vertices, "target " << target << " is out of range");
  GEODESIA_REQUIRE(std::isfinite(distance[target]), "target " << target << " is not reached");
  const FanFrames fans{em, em.mesh};
  auto vi = [&](index_t v) { return em.inner_vertex(v); };
  // (face, angle inside it) of fan angle alpha at v, the face in the caller's numbering.
  auto face_of = [&](index_t v, double alpha) {
    const auto [g, beta] = fans.face_of(vi(v), alpha);
    return std::make_pair(em.user_face(g), beta);
  };
  auto vertex_step = [&](index_t v) {
    GEODESIA_REQUIRE(m.vertex_face_offsets[v + 1] > m.vertex_face_offsets[v], "vertex " << v << " is on no face");
    const index_t f = m.vertex_faces[m.vertex_face_offsets[v]];
    TraceStep s{f, {0, 0, 0}};
    s.bary[corner_of(m, f, v)] = 1;
    return s;
  };
  // A straightest trace of `length` from vertex `at`, at angle beta inside face g.
  auto trace_from = [&](index_t at, index_t g, double beta, double length) {
    const int c = corner_of(m, g, at);
    GEODESIA_REQUIRE(c >= 0, "exact path: vertex " << at << " is not on face " << g);
    const double* p = vertices + 3 * at;
    const double* q = vertices + 3 * m.faces[3 * g + (c + 1) % 3];
    const double* r = vertices + 3 * m.faces[3 * g + (c + 2) % 3];
    double e[3], w[3], n[3];
    for (int i = 0; i < 3; ++i) e[i] = q[i] - p[i], w[i] = r[i] - p[i];
    n[0] = e[1] * w[2] - e[2] * w[1], n[1] = e[2] * w[0] - e[0] * w[2], n[2] = e[0] * w[1] - e[1] * w[0];
    const double le = std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
    const double ln = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    GEODESIA_REQUIRE(le > 0 && ln > 0, "degenerate face " << g << " on the path");
    double u[3], perp[3], dir[3];
    for (int i = 0; i < 3; ++i) u[i] = e[i] / le, n[i] /= ln;
    perp[0] = n[1] * u[2] - n[2] * u[1], perp[1] = n[2] * u[0] - n[0] * u[2], perp[2] = n[0] * u[1] - n[1] * u[0];
    for (int i = 0; i < 3; ++i) dir[i] = std::cos(beta) * u[i] + std::sin(beta) * perp[i];
    TraceStep start{g, {0, 0, 0}};
    start.bary[c] = 1;
    TraceOptions o;
    o.length = std::max(length, 0.0);
    return trace_geodesic(m, vertices, start, dir, o);
  };
  // How far a trace ends from vertex v.
  auto miss = [&](const TraceOutput& t, index_t v) {
    const TraceStep& e = t.points.back();
    double s2 = 0;
    for (int i = 0; i < 3; ++i) {
      double x = 0;
      for (int k = 0; k < 3; ++k) x += e.bary[k] * vertices[3 * m.faces[3 * e.face + k] + i];
      s2 += (x - vertices[3 * v + i]) * (x - vertices[3 * v + i]);
    }
    return std::sqrt(s2);
  };
  std::vector<TraceStep> out{vertex_step(target)};
  index_t x = target;
  for (index_t guard = 0; guard < m.n_vertices + 1; ++guard) {
    if (distance[x] == 0) return out;  // a source vertex
    const index_t f = in_face[x];
    GEODESIA_REQUIRE(f >= 0, "no arrival recorded at vertex " << x);
    const index_t origin = in_origin[x];
    double length = distance[x] - in_sigma[x];
    index_t g = f;
    double beta = in_angle[x];
    if (em.single_fan[vi(x)]) {
      const double alpha = em.fan_angle(vi(x), em.inner_face(f), in_angle[x]);
      if (!std::isnan(alpha)) std::tie(g, beta) = face_of(x, alpha);
    }
    // A direction along an edge: walk the edge (a trace would graze it), straight on through
    // vertices, until the length is used up or the bend vertex is reached.
    index_t at = x;
    bool arrived = false;
    for (index_t walk = 0; walk < m.n_vertices; ++walk) {
      const int c = corner_of(m, g, at);
      GEODESIA_REQUIRE(c >= 0, "exact path: vertex " << at << " is not on face " << g);
      const double theta = em.corner_angle[3 * em.inner_face(g) + c];
      const index_t q = beta <= 1e-9 ? m.faces[3 * g + (c + 1) % 3]
                        : beta >= theta - 1e-9 ? m.faces[3 * g + (c + 2) % 3] : -1;
      if (q < 0) break;
      const double step = distance3(vertices, at, q);
      out.push_back(vertex_step(q));
      length -= step;
      const index_t from = at;
      at = q;
      if (q == origin || length <= 1e-9 * std::max(step, 1e-300) || !em.single_fan[vi(q)]) {
        arrived = true;
        break;
      }
      const double back = fans.edge_angle(vi(q), vi(from));
      // On through q: with π on one side or the other, or equal angles (the same at a flat
      // vertex). The ray grazed q, so which one depends on the side the light passed; keep the
      // continuation that lands on the bend vertex.
      const double half = 0.5 * em.total_angle[vi(q)];
      if (em.fan_is_open(vi(q))) {
        std::tie(g, beta) = face_of(q, back < half ? back + kPi : back - kPi);
        continue;
      }
      std::tie(g, beta) = face_of(q, back + half);
      if (origin >= 0) {
        double best = miss(trace_from(q, g, beta, length), origin);
        for (const double turn : {kPi, 2 * half - kPi}) {
          const auto [h, b] = face_of(q, back + turn);
          const double e = miss(trace_from(q, h, b, length), origin);
          if (e < best) best = e, g = h, beta = b;
        }
      }
    }
    if (!arrived) {
      const TraceOutput t = trace_from(at, g, beta, length);
      for (std::size_t k = 1; k < t.points.size(); ++k) out.push_back(t.points[k]);
    }
    if (origin < 0) return out;  // reached the source point
    out.back() = vertex_step(origin);
    x = origin;
  }
  GEODESIA_REQUIRE(false, "exact path did not reach a source");
  return out;
}

}  // namespace geodesia
