#include "path_correction.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "plane_geometry.h"
#include "require.h"

namespace geodesia {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();

// A path point: a mesh vertex, a point (h, t) inside an edge (t from origin(h) to dest(h)), or
// a point inside a face (only the path's ends).
struct Pt {
  enum Kind { kVertex, kEdge, kFace } kind;
  index_t v = -1, h = -1, f = -1;
  double t = 0;
  double b[3] = {0, 0, 0};  // face points: per halfedge of f, starting at face_halfedge(f)
};

struct Corrector {
  const SignpostTriangulation& m;

  std::vector<index_t> faces_of(const Pt& p) const {
    std::vector<index_t> out;
    if (p.kind == Pt::kFace) {
      out.push_back(p.f);
    } else if (p.kind == Pt::kEdge) {
      for (index_t g : {p.h, SignpostTriangulation::twin(p.h)})
        if (m.face(g) >= 0) out.push_back(m.face(g));
    } else {
      const index_t start = m.vertex_halfedge(p.v);
      index_t g = start;
      for (index_t guard = 0; g >= 0 && guard <= 2 * m.n_edges(); ++guard) {
        if (m.face(g) >= 0) out.push_back(m.face(g));
        g = m.ccw(g);
        if (g == start) break;
      }
    }
    return out;
  }

  index_t common_face(const Pt& a, const Pt& b) const {
    const std::vector<index_t> fa = faces_of(a), fb = faces_of(b);
    for (index_t f : fa)
      if (std::find(fb.begin(), fb.end(), f) != fb.end()) return f;
    return -1;
  }

  index_t common_face(const Pt& a, const Pt& b, const Pt& c) const {
    const std::vector<index_t> fa = faces_of(a), fb = faces_of(b), fc = faces_of(c);
    for (index_t f : fa)
      if (std::find(fb.begin(), fb.end(), f) != fb.end() && std::find(fc.begin(), fc.end(), f) != fc.end()) return f;
    return -1;
  }

  // Face f laid out with its halfedge g from po to pd: positions of (g, next g, prev g)'s origins.
  struct Layout {
    index_t hs[3];
    Vec2 p[3];
  };
  Layout layout(index_t g, Vec2 po, Vec2 pd) const {
    Layout l;
    l.hs[0] = g, l.hs[1] = m.next(g), l.hs[2] = m.prev(g);
    l.p[0] = po, l.p[1] = pd;
    l.p[2] = place_left(po, pd, m.length(SignpostTriangulation::edge(l.hs[2])),
                        m.length(SignpostTriangulation::edge(l.hs[1])));
    return l;
  }
  Layout layout(index_t f) const {
    const index_t g = m.face_halfedge(f);
    return layout(g, {0, 0}, {m.length(SignpostTriangulation::edge(g)), 0});
  }
  // Where p (which lies in the laid-out face) is.
  Vec2 position(const Layout& l, const Pt& p) const {
    if (p.kind == Pt::kFace) {
      Vec2 x{0, 0};
      const index_t g0 = m.face_halfedge(p.f);
      for (int k = 0; k < 3; ++k) {
        index_t g = g0;
        for (int s = 0; s < k; ++s) g = m.next(g);
        for (int q = 0; q < 3; ++q)
          if (l.hs[q] == g) x = x + p.b[k] * l.p[q];
      }
      return x;
    }
    auto at = [&](index_t v) {
      for (int q = 0; q < 3; ++q)
        if (m.origin(l.hs[q]) == v) return l.p[q];
      return Vec2{kInf, kInf};
    };
    if (p.kind == Pt::kVertex) return at(p.v);
    return (1 - p.t) * at(m.origin(p.h)) + p.t * at(m.dest(p.h));
  }

  double segment(const Pt& a, const Pt& b) const {
    const index_t f = common_face(a, b);
    GEODESIA_REQUIRE(f >= 0, "consecutive path points share no face");
    const Layout l = layout(f);
    return norm(position(l, a) - position(l, b));
  }

  // Polar position of p about vertex v: (angle in v's coordinate, radius).
  bool polar(index_t v, const Pt& p, double* angle, double* radius) const {
    const std::vector<index_t> fp = faces_of(p);
    const index_t start = m.vertex_halfedge(v);
    index_t g = start;
    for (index_t guard = 0; g >= 0 && guard <= 2 * m.n_edges(); ++guard) {
      if (m.face(g) >= 0 && std::find(fp.begin(), fp.end(), m.face(g)) != fp.end()) {
        const Layout l = layout(g, {0, 0}, {m.length(SignpostTriangulation::edge(g)), 0});
        const Vec2 x = position(l, p);
        *angle = m.signpost(g) + std::atan2(x.y, x.x);
        if (!m.on_boundary(v)) *angle = std::fmod(*angle + m.total_angle(v), m.total_angle(v));
        *radius = norm(x);
        return true;
      }
      g = m.ccw(g);
      if (g == start) break;
    }
    return false;
  }

  // Side angles at vertex v between the path's neighbours q (before) and r (after): ccw from q
  // to r, and ccw from r to q (infinite where the sweep would cross the boundary).
  void sides(index_t v, double aq, double ar, double* q_to_r, double* r_to_q) const {
    if (m.on_boundary(v)) {
      *q_to_r = ar >= aq ? ar - aq : kInf;
      *r_to_q = aq >= ar ? aq - ar : kInf;
      return;
    }
    double a = ar - aq;
    if (a < 0) a += m.total_angle(v);
    *q_to_r = a;
    *r_to_q = m.total_angle(v) - a;
  }

  // Straightens the run of edge points strictly between fixed points i0 and i1 through their
  // unfolded strip. Returns 0 when nothing moved, 1 when points moved, 2 when one snapped to a vertex.
  int straighten(std::vector<Pt>& path, std::size_t i0, std::size_t i1) const {
    const Pt& a = path[i0];
    const index_t e1 = SignpostTriangulation::edge(path[i0 + 1].h);
    index_t g = -1;
    for (index_t c : {2 * e1, 2 * e1 + 1}) {
      const std::vector<index_t> fa = faces_of(a);
      if (m.face(c) >= 0 && std::find(fa.begin(), fa.end(), m.face(c)) != fa.end()) g = c;
    }
    if (g < 0) return 0;
    Layout l = layout(m.face(g));
    const Vec2 pa = position(l, a);
    struct Crossing {
      index_t g;
      Vec2 po, pd;
    };
    std::vector<Crossing> crossings;
    for (std::size_t j = i0 + 1; j < i1; ++j) {
      const index_t e = SignpostTriangulation::edge(path[j].h);
      int q = -1;
      for (int k = 0; k < 3; ++k)
        if (SignpostTriangulation::edge(l.hs[k]) == e) q = k;
      if (q < 0) return 0;  // the strip does not continue through this edge
      const Crossing c{l.hs[q], l.p[q], l.p[(q + 1) % 3]};
      crossings.push_back(c);
      const index_t across = SignpostTriangulation::twin(c.g);
      if (m.face(across) < 0) return 0;
      l = layout(across, c.pd, c.po);
    }
    const std::vector<index_t> fb = faces_of(path[i1]);
    if (std::find(fb.begin(), fb.end(), m.face(l.hs[0])) == fb.end()) return 0;
    const Vec2 pb = position(l, path[i1]);
    // The line A-B must separate every crossed edge's endpoints; where it passes beyond one, the
    // path has to touch the endpoint that pokes furthest across the line.
    const Vec2 d = pb - pa;
    std::vector<double> u(crossings.size());
    double poke = 0;
    index_t touch = -1;
    std::size_t touch_at = 0;
    for (std::size_t k = 0; k < crossings.size(); ++k) {
      const double so = cross(d, crossings[k].po - pa), sd = cross(d, crossings[k].pd - pa);
      if ((so > 0 && sd > 0) || (so < 0 && sd < 0)) {
        const bool origin_nearer = std::abs(so) < std::abs(sd);
        const double depth = std::min(std::abs(so), std::abs(sd));
        if (depth > poke) {
          poke = depth;
          touch = origin_nearer ? m.origin(crossings[k].g) : m.dest(crossings[k].g);
          touch_at = k;
        }
        u[k] = origin_nearer ? 0 : 1;
      } else {
        u[k] = so != sd ? so / (so - sd) : 0.5;
      }
    }
    if (touch >= 0) {
      path[i0 + 1 + touch_at] = Pt{Pt::kVertex, touch};
      return 2;
    }
    bool moved = false;
    for (std::size_t k = 0; k < crossings.size(); ++k) {
      Pt& p = path[i0 + 1 + k];
      const double t_old = p.h == crossings[k].g ? p.t : 1 - p.t;
      moved = moved || std::abs(u[k] - t_old) > 1e-14;
      p.h = crossings[k].g;
      p.t = u[k];
      if (u[k] <= 0 || u[k] >= 1) p = Pt{Pt::kVertex, u[k] <= 0 ? m.origin(crossings[k].g) : m.dest(crossings[k].g)};
    }
    return moved ? 1 : 0;
  }

  // Releases path vertex i when a side angle is < π: the crossings of the straight line across
  // that side's unfolded fan replace it. Returns true when it did.
  bool release(std::vector<Pt>& path, std::size_t i, double tolerance, std::size_t* inserted) const {
    const index_t v = path[i].v;
    double aq, rq, ar, rr;
    if (!polar(v, path[i - 1], &aq, &rq) || !polar(v, path[i + 1], &ar, &rr)) return false;
    double q_to_r, r_to_q;
    sides(v, aq, ar, &q_to_r, &r_to_q);
    const double smaller = std::min(q_to_r, r_to_q);
    if (!(smaller < kPi - tolerance)) return false;
    // Sweep ccw from `from` over `theta`; x at angle 0 and y at angle theta in the unfolding.
    const bool forward = q_to_r <= r_to_q;
    const double from = forward ? aq : ar, theta = smaller;
    const Vec2 x{forward ? rq : rr, 0};
    const Vec2 y = (forward ? rr : rq) * Vec2{std::cos(theta), std::sin(theta)};
    std::vector<std::pair<double, Pt>> hits;
    const index_t start = m.vertex_halfedge(v);
    index_t g = start;
    for (index_t guard = 0; g >= 0 && guard <= 2 * m.n_edges(); ++guard) {
      double alpha = m.signpost(g) - from;
      if (!m.on_boundary(v) && alpha < 0) alpha += m.total_angle(v);
      if (alpha > 1e-12 && alpha < theta - 1e-12) {
        const Vec2 dir{std::cos(alpha), std::sin(alpha)}, xy = y - x;
        const double den = cross(dir, xy);
        const double rho = den != 0 ? cross(x, xy) / den : 0;
        const double len = m.length(SignpostTriangulation::edge(g));
        Pt p{Pt::kEdge};
        if (rho >= len * (1 - 1e-12)) {
          p = Pt{Pt::kVertex, m.dest(g)};
        } else {
          p.h = g;
          p.t = std::max(rho, 0.0) / len;
        }
        hits.push_back({alpha, p});
      }
      g = m.ccw(g);
      if (g == start) break;
    }
    std::sort(hits.begin(), hits.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    if (!forward) std::reverse(hits.begin(), hits.end());
    std::vector<Pt> repl;
    for (const auto& [alpha, p] : hits) repl.push_back(p);
    path.erase(path.begin() + static_cast<std::ptrdiff_t>(i));
    path.insert(path.begin() + static_cast<std::ptrdiff_t>(i), repl.begin(), repl.end());
    *inserted = repl.size();
    return true;
  }

  bool same(const Pt& a, const Pt& b) const {
    if (a.kind == Pt::kVertex && b.kind == Pt::kVertex) return a.v == b.v;
    if (a.kind == Pt::kEdge && b.kind == Pt::kEdge) {
      if (a.h == b.h) return std::abs(a.t - b.t) < 1e-15;
      if (a.h == SignpostTriangulation::twin(b.h)) return std::abs(a.t - (1 - b.t)) < 1e-15;
    }
    return false;
  }

  // Drops repeated points and points whose neighbours share a face with them (the straight
  // segment inside that face is shorter).
  bool simplify(std::vector<Pt>& path) const {
    bool changed = false;
    std::vector<Pt> out;
    for (const Pt& p : path) {
      if (!out.empty() && same(out.back(), p)) {
        changed = true;
        continue;
      }
      while (out.size() >= 2 && common_face(out[out.size() - 2], out.back(), p) >= 0) {
        out.pop_back();
        changed = true;
      }
      out.push_back(p);
    }
    path.swap(out);
    return changed;
  }

  Pt from_input(const InputPoint& q) const {
    GEODESIA_REQUIRE(q.face >= 0 && q.face < m.n_faces(), "face " << q.face << " is out of range");
    index_t hs[3];
    hs[0] = m.face_halfedge(q.face), hs[1] = m.next(hs[0]), hs[2] = m.next(hs[1]);
    double w[3];
    for (int k = 0; k < 3; ++k) {
      w[k] = q.bary[m.input_slot(hs[k])];
      GEODESIA_REQUIRE(std::isfinite(w[k]), "barycentric coordinates must be finite");
    }
    const double sum = w[0] + w[1] + w[2];
    for (double& x : w) x /= sum;
    for (int k = 0; k < 3; ++k)
      if (w[k] > 1 - 1e-9) return Pt{Pt::kVertex, m.origin(hs[k])};
    for (int k = 0; k < 3; ++k)
      if (w[k] < 1e-12) {  // on the edge opposite corner k
        Pt p{Pt::kEdge};
        p.h = hs[(k + 1) % 3];
        p.t = w[(k + 2) % 3] / (w[(k + 1) % 3] + w[(k + 2) % 3]);
        return p;
      }
    Pt p{Pt::kFace};
    p.f = q.face;
    for (int k = 0; k < 3; ++k) p.b[k] = w[k];
    return p;
  }

  InputPoint to_input(const Pt& p) const {
    if (p.kind == Pt::kVertex) return m.input_vertex(p.v);
    InputPoint q{-1, {0, 0, 0}};
    if (p.kind == Pt::kFace) {
      q.face = p.f;
      index_t g = m.face_halfedge(p.f);
      for (int k = 0; k < 3; ++k, g = m.next(g)) q.bary[m.input_slot(g)] = p.b[k];
      return q;
    }
    const bool inside = m.face(p.h) >= 0;
    const index_t g = inside ? p.h : SignpostTriangulation::twin(p.h);
    const double t = inside ? p.t : 1 - p.t;  // along g
    q.face = m.face(g);
    q.bary[m.input_slot(g)] = 1 - t;
    q.bary[m.input_slot(m.next(g))] = t;
    return q;
  }
};

}  // namespace

CorrectionResult correct_path(const SignpostTriangulation& mesh, const std::vector<InputPoint>& input,
                              const CorrectionOptions& o) {
  GEODESIA_REQUIRE(input.size() >= 2, "a path needs at least two points");
  GEODESIA_REQUIRE(o.angle_tolerance >= 0 && o.angle_tolerance < kPi, "angle_tolerance must be in [0, pi)");
  const Corrector c{mesh};
  std::vector<Pt> path;
  for (const InputPoint& q : input) path.push_back(c.from_input(q));
  for (std::size_t i = 0; i + 1 < path.size(); ++i)
    GEODESIA_REQUIRE(c.same(path[i], path[i + 1]) || c.common_face(path[i], path[i + 1]) >= 0,
                     "path points " << i << " and " << i + 1 << " share no face");
  const std::int64_t cap = o.max_passes > 0 ? o.max_passes : 100000;
  CorrectionResult r;
  for (; r.passes < cap; ++r.passes) {
    bool changed = c.simplify(path), snapped = false;
    // Runs of edge points between fixed points, each straightened through its strip.
    for (std::size_t i0 = 0; i0 + 1 < path.size();) {
      std::size_t i1 = i0 + 1;
      while (i1 < path.size() && path[i1].kind == Pt::kEdge) ++i1;
      if (i1 >= path.size()) break;
      const int moved = i1 > i0 + 1 ? c.straighten(path, i0, i1) : 0;
      changed = changed || moved > 0;
      snapped = snapped || moved == 2;
      i0 = i1;
    }
    c.simplify(path);
    // Vertices are judged only once the runs beside them are straight (no snap this pass):
    // their side angles are meaningful then.
    for (std::size_t i = 1; !snapped && i + 1 < path.size(); ++i) {
      std::size_t inserted = 0;
      if (path[i].kind == Pt::kVertex && c.release(path, i, o.angle_tolerance, &inserted)) {
        changed = true;
        i += inserted;  // skip the new points and their right neighbour (its left one moved)
      }
    }
    if (!changed) break;
  }
  r.max_bend = 0;
  for (std::size_t i = 1; i + 1 < path.size(); ++i)
    if (path[i].kind == Pt::kVertex) {
      double aq, rq, ar, rr, q_to_r, r_to_q;
      if (c.polar(path[i].v, path[i - 1], &aq, &rq) && c.polar(path[i].v, path[i + 1], &ar, &rr)) {
        c.sides(path[i].v, aq, ar, &q_to_r, &r_to_q);
        r.max_bend = std::max(r.max_bend, kPi - std::min(q_to_r, r_to_q));
      }
    }
  for (std::size_t i = 0; i < path.size(); ++i) {
    r.points.push_back(c.to_input(path[i]));
    if (path[i].kind == Pt::kVertex) r.vertices.push_back(path[i].v);
    if (i > 0) r.length += c.segment(path[i - 1], path[i]);
  }
  return r;
}

}  // namespace geodesia
