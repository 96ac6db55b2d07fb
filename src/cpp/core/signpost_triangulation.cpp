#include "signpost_triangulation.h"

#include <algorithm>
#include <cmath>

#include "plane_geometry.h"
#include "require.h"

namespace geodesia {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = 1e300;

}  // namespace

double triangle_angle(double a, double b, double c) {
  const double num = (c - a + b) * (c + a - b);
  const double den = (a + b + c) * (a + b - c);
  if (!(num > 0)) return 0;
  if (!(den > 0)) return kPi;
  return 2 * std::atan(std::sqrt(num / den));
}

SignpostTriangulation::SignpostTriangulation(const MeshConnectivity& m, const double* lengths, std::int64_t n) {
  GEODESIA_REQUIRE(n == m.n_edges(), "expected " << m.n_edges() << " edge lengths, got " << n);
  GEODESIA_REQUIRE(m.nonmanifold_edges.empty(),
                   "edge " << (m.nonmanifold_edges.empty() ? 0 : m.nonmanifold_edges[0]) << " is non-manifold");
  GEODESIA_REQUIRE(m.nonmanifold_vertices.empty(),
                   "vertex " << (m.nonmanifold_vertices.empty() ? 0 : m.nonmanifold_vertices[0]) << " is non-manifold");
  GEODESIA_REQUIRE(m.inconsistent_edges.empty(), "the faces are not consistently oriented");
  const index_t ne = m.n_edges(), nv = m.n_vertices;
  for (index_t e = 0; e < ne; ++e)
    GEODESIA_REQUIRE(std::isfinite(lengths[e]) && lengths[e] > 0, "edge " << e << " has length " << lengths[e]);
  length_.assign(lengths, lengths + ne);
  input_edge_.assign(ne, 1);
  next_.assign(2 * std::size_t(ne), -1);
  face_.assign(2 * std::size_t(ne), -1);
  origin_.resize(2 * std::size_t(ne));
  in_slot_.assign(2 * std::size_t(ne), -1);
  face_halfedge_.assign(m.n_faces, -1);
  for (index_t e = 0; e < ne; ++e) {
    origin_[2 * e] = m.edges[2 * e];
    origin_[2 * e + 1] = m.edges[2 * e + 1];
  }
  for (index_t f = 0; f < m.n_faces; ++f) {
    index_t hs[3];
    for (int i = 0; i < 3; ++i) {
      const index_t e = m.face_edges[3 * f + i];
      hs[i] = origin_[2 * e] == m.faces[3 * f + i] ? 2 * e : 2 * e + 1;
      GEODESIA_REQUIRE(face_[hs[i]] < 0, "the faces are not consistently oriented (edge " << e << ")");
      face_[hs[i]] = f;
      in_slot_[hs[i]] = static_cast<signed char>(i);
    }
    for (int i = 0; i < 3; ++i) next_[hs[i]] = hs[(i + 1) % 3];
    face_halfedge_[f] = hs[0];
    const double a = length_[edge(hs[0])], b = length_[edge(hs[1])], c = length_[edge(hs[2])];
    GEODESIA_REQUIRE(a < b + c && b < c + a && c < a + b, "face " << f << " violates the triangle inequality");
  }
  vertex_halfedge_.assign(nv, -1);
  on_boundary_.assign(nv, 0);
  for (index_t h = 0; h < 2 * ne; ++h)
    if (face_[h] >= 0 && vertex_halfedge_[origin_[h]] < 0) vertex_halfedge_[origin_[h]] = h;
  for (index_t h = 0; h < 2 * ne; ++h)  // on the boundary, angle 0 is along the boundary edge
    if (face_[h] >= 0 && face_[h ^ 1] < 0) {
      vertex_halfedge_[origin_[h]] = h;
      on_boundary_[origin_[h]] = 1;
    }
  signpost_.assign(2 * std::size_t(ne), 0);
  total_angle_.assign(nv, 0);
  for (index_t v = 0; v < nv; ++v) {
    const index_t ref = vertex_halfedge_[v];
    if (ref < 0) continue;
    double phi = 0;
    index_t h = ref;
    for (index_t guard = 0; guard <= 2 * ne; ++guard) {
      signpost_[h] = phi;
      if (face_[h] < 0) break;
      phi += corner_angle(h);
      h = ccw(h);
      if (h == ref) break;
    }
    total_angle_[v] = phi;
  }
  in_next_ = next_;
  in_origin_ = origin_;
  in_face_ = face_;
  in_ref_ = vertex_halfedge_;
  in_face_halfedge_ = face_halfedge_;
  in_length_ = length_;
  n_input_vertices_ = nv;
  location_.resize(nv);
  angle_offset_.assign(nv, 0);
}

double SignpostTriangulation::corner_angle(index_t h) const {
  return triangle_angle(length_[edge(h)], length_[edge(prev(h))], length_[edge(next(h))]);
}

index_t SignpostTriangulation::find_halfedge(index_t a, index_t b) const {
  const index_t start = vertex_halfedge_[a];
  if (start < 0) return -1;
  index_t h = start;
  for (index_t guard = 0; guard <= 2 * n_edges() && h >= 0; ++guard) {
    if (dest(h) == b) return h;
    h = ccw(h);
    if (h == start) break;
  }
  return -1;
}

double SignpostTriangulation::wrap(index_t v, double angle) const {
  const double theta = total_angle_[v];
  if (on_boundary_[v]) return std::min(std::max(angle, 0.0), theta);
  angle = std::fmod(angle, theta);
  if (angle < 0) angle += theta;
  return angle >= theta ? angle - theta : angle;
}

bool SignpostTriangulation::flip(index_t e, double tolerance) {
  const index_t h = 2 * e, t = 2 * e + 1;
  const index_t A = face_[h], B = face_[t];
  if (A < 0 || B < 0 || A == B) return false;
  const index_t hn = next_[h], hp = next_[hn], tn = next_[t], tp = next_[tn];
  if (edge(hn) == edge(tp) || edge(hp) == edge(tn)) return false;  // i or j would keep one edge
  const index_t i = origin_[h], j = origin_[t], k = origin_[hp], l = origin_[tp];
  // The diamond: i at 0, j on +x, k above, l below.
  const double lij = length_[e], lik = length_[edge(hp)], lil = length_[edge(tn)];
  const double ai = corner_angle(h), bi = corner_angle(tn);
  const Vec2 pi{0, 0}, pj{lij, 0}, pk{lik * std::cos(ai), lik * std::sin(ai)}, pl{lil * std::cos(bi), -lil * std::sin(bi)};
  const double quad = 0.5 * lij * (pk.y - pl.y);
  const double area_lki = 0.5 * cross(pk - pl, pi - pl), area_klj = 0.5 * cross(pl - pk, pj - pk);
  if (!(area_lki > tolerance * quad && area_klj > tolerance * quad)) return false;
  const double lkl = std::hypot(pk.x - pl.x, pk.y - pl.y);
  if (!(std::isfinite(lkl) && lkl > 0)) return false;
  if (logging_) {
    Undo u{e, i, j, vertex_halfedge_[i], vertex_halfedge_[j], {}, {}, {origin_[h], origin_[t]},
           {signpost_[h], signpost_[t]}, length_[e], bool(input_edge_[e])};
    const index_t ids[6] = {h, hn, hp, t, tn, tp};
    for (int q = 0; q < 6; ++q) u.next[q] = next_[ids[q]], u.face[q] = face_[ids[q]];
    undo_.push_back(u);
  }
  // A' = (h: l->k, hp: k->i, tn: i->l), B' = (t: k->l, tp: l->j, hn: j->k).
  next_[h] = hp, next_[hp] = tn, next_[tn] = h;
  next_[t] = tp, next_[tp] = hn, next_[hn] = t;
  face_[hp] = A, face_[tn] = A, face_[tp] = B, face_[hn] = B;
  origin_[h] = l, origin_[t] = k;
  face_halfedge_[A] = h, face_halfedge_[B] = t;  // true before and after the flip: rollback keeps them
  length_[e] = lkl;
  input_edge_[e] = 0;
  if (vertex_halfedge_[i] == h) vertex_halfedge_[i] = tn;
  if (vertex_halfedge_[j] == t) vertex_halfedge_[j] = hn;
  // Each new signpost from its clockwise neighbour plus the corner between them (no drift).
  signpost_[t] = wrap(k, signpost_[hp] + corner_angle(hp));
  signpost_[h] = wrap(l, signpost_[tp] + corner_angle(tp));
  return true;
}

void SignpostTriangulation::checkpoint() {
  undo_.clear();
  snapshot_ = Snapshot{};
  logging_ = true;
}

void SignpostTriangulation::take_snapshot() {
  if (!logging_ || snapshot_.taken) return;
  snapshot_ = Snapshot{next_, origin_, face_, vertex_halfedge_, face_halfedge_, length_, signpost_, total_angle_,
                       angle_offset_, on_boundary_, input_edge_, location_, undo_.size(), true};
}

void SignpostTriangulation::rollback() {
  if (snapshot_.taken) {  // back to the state before the first split, then undo earlier flips
    Snapshot& sn = snapshot_;
    next_.swap(sn.next), origin_.swap(sn.origin), face_.swap(sn.face);
    vertex_halfedge_.swap(sn.vertex_halfedge), face_halfedge_.swap(sn.face_halfedge);
    length_.swap(sn.length), signpost_.swap(sn.signpost), total_angle_.swap(sn.total_angle);
    angle_offset_.swap(sn.angle_offset), on_boundary_.swap(sn.on_boundary), input_edge_.swap(sn.input_edge);
    location_.swap(sn.location);
    undo_.resize(sn.undo_size);
    snapshot_ = Snapshot{};
  }
  for (auto it = undo_.rbegin(); it != undo_.rend(); ++it) {
    const Undo& u = *it;
    const index_t h = 2 * u.e, t = h + 1;
    // Before the flip, h's successors were (hn, hp) and t's (tn, tp); they are still the same ids.
    const index_t hn = u.next[0], hp = u.next[1], tn = u.next[3], tp = u.next[4];
    const index_t ids[6] = {h, hn, hp, t, tn, tp};
    for (int q = 0; q < 6; ++q) next_[ids[q]] = u.next[q], face_[ids[q]] = u.face[q];
    origin_[h] = u.origin[0], origin_[t] = u.origin[1];
    signpost_[h] = u.signpost[0], signpost_[t] = u.signpost[1];
    length_[u.e] = u.length;
    input_edge_[u.e] = u.input_edge;
    vertex_halfedge_[u.i] = u.vh_i, vertex_halfedge_[u.j] = u.vh_j;
  }
  undo_.clear();
}

index_t SignpostTriangulation::split_edge(index_t e, double t) {
  GEODESIA_REQUIRE(e >= 0 && e < n_edges(), "edge " << e << " is out of range");
  GEODESIA_REQUIRE(t > 0 && t < 1, "split parameter must be in (0, 1)");
  take_snapshot();
  const index_t h = 2 * e, th = 2 * e + 1;
  const index_t i = origin_[h], j = origin_[th];
  const double len = length_[e];
  // Where the new vertex is on the input, and its frame: walk the edge from i for t·ℓ.
  const Walk w = walk_input(i, signpost_[h], t * len);
  const index_t m = n_vertices();
  const bool boundary = face_[h] < 0 || face_[th] < 0;
  GEODESIA_REQUIRE(face_[h] >= 0, "split_edge: halfedge 2e must have a face");
  total_angle_.push_back(boundary ? kPi : 2 * kPi);
  on_boundary_.push_back(boundary);
  location_.push_back(w.end);
  angle_offset_.push_back(w.end_angle);
  const index_t e1 = n_edges();  // m -> j
  auto add_edge = [&](double l, bool input) {
    const index_t id = n_edges();
    length_.push_back(l);
    input_edge_.push_back(input);
    for (int q = 0; q < 2; ++q) next_.push_back(-1), origin_.push_back(-1), face_.push_back(-1), signpost_.push_back(0);
    return id;
  };
  const bool was_input = input_edge_[e];
  add_edge((1 - t) * len, was_input);
  const index_t h1 = 2 * e1, t1 = 2 * e1 + 1;
  // Face A = (i, j, k) splits into A = (i, m, k) and A2 = (m, j, k).
  const index_t hn = next_[h], hp = next_[hn];
  const index_t k = origin_[hp];
  const double ai = corner_angle(h), lik = length_[edge(hp)];
  // The corner at i on the other side, before any length changes.
  const double bi = face_[th] >= 0 ? corner_angle(next_[th]) : 0;
  const Vec2 pk{lik * std::cos(ai), lik * std::sin(ai)}, pm{t * len, 0};
  const index_t e2 = add_edge(norm(pk - pm), false);
  const index_t a1 = 2 * e2, a2 = 2 * e2 + 1;  // m -> k, k -> m
  const index_t A = face_[h], A2 = static_cast<index_t>(face_halfedge_.size());
  face_halfedge_.push_back(h1);
  length_[e] = t * len;
  origin_[th] = m, origin_[h1] = m, origin_[t1] = j, origin_[a1] = m, origin_[a2] = k;
  next_[h] = a1, next_[a1] = hp, next_[hp] = h;
  next_[h1] = hn, next_[hn] = a2, next_[a2] = h1;
  face_[a1] = A, face_[h1] = A2, face_[hn] = A2, face_[a2] = A2;
  face_halfedge_[A] = h;
  index_t b1 = -1, b2 = -1, l = -1, tp = -1;
  if (face_[th] >= 0) {  // face B = (j, i, l) splits into B = (m, i, l) and B2 = (j, m, l)
    const index_t tn = next_[th];
    tp = next_[tn];
    l = origin_[tp];
    const double lil = length_[edge(tn)];
    const Vec2 pl{lil * std::cos(bi), -lil * std::sin(bi)};
    const index_t e3 = add_edge(norm(pl - pm), false);
    b2 = 2 * e3, b1 = 2 * e3 + 1;  // m -> l, l -> m
    const index_t B = face_[th], B2 = static_cast<index_t>(face_halfedge_.size());
    face_halfedge_.push_back(t1);
    origin_[b2] = m, origin_[b1] = l;
    next_[th] = tn, next_[tn] = b1, next_[b1] = th;
    next_[t1] = b2, next_[b2] = tp, next_[tp] = t1;
    face_[b1] = B, face_[t1] = B2, face_[b2] = B2, face_[tp] = B2;
    face_halfedge_[B] = th;
  }
  vertex_halfedge_.push_back(h1);
  if (vertex_halfedge_[j] == th) vertex_halfedge_[j] = t1;
  // Signposts: i -> m and j -> m keep the old directions; m's frame starts along m -> j.
  signpost_[t1] = signpost_[th];
  signpost_[h1] = 0;
  signpost_[a1] = corner_angle(h1);
  signpost_[th] = signpost_[a1] + corner_angle(a1);
  if (b2 >= 0) signpost_[b2] = signpost_[th] + corner_angle(th);
  signpost_[a2] = wrap(k, signpost_[hp] + corner_angle(hp));
  if (b1 >= 0) signpost_[b1] = wrap(l, signpost_[tp] + corner_angle(tp));
  return m;
}

InputPoint SignpostTriangulation::input_vertex(index_t v) const {
  if (v >= n_input_vertices_) return location_[v];
  const index_t h = in_ref_[v];
  InputPoint p{in_face_[h], {0, 0, 0}};
  p.bary[in_slot_[h]] = 1;
  return p;
}

std::vector<InputPoint> SignpostTriangulation::trace_to_input(index_t h, bool* reached) const {
  std::vector<InputPoint> out{input_vertex(origin(h))};
  const index_t target = dest(h);
  if (input_edge_[edge(h)]) {
    out.push_back(input_vertex(target));
    *reached = true;
    return out;
  }
  Walk w = walk_input(origin(h), signpost_[h], length_[edge(h)]);
  bool near = false;
  if (target < n_input_vertices_) {
    // Crossings of edges at the target happen only numerically, right at the end: drop them.
    while (!w.crossed.empty() &&
           (in_origin_[w.crossed.back()] == target || in_origin_[twin(w.crossed.back())] == target)) {
      w.crossed.pop_back();
      w.crossings.pop_back();
    }
    // The face the walk ended in after the last kept crossing (or the one it never left).
    index_t g = w.crossed.empty() ? (w.last_face >= 0 ? in_face_halfedge_[w.last_face] : -1) : twin(w.crossed.back());
    if (g >= 0 && in_face_[g] >= 0)
      for (int q = 0; q < 3; ++q, g = in_next_[g]) near = near || in_origin_[g] == target;
  } else {
    const InputPoint& goal = location_[target];
    near = !w.left_surface && w.last_face == goal.face;
    if (!near && !w.left_surface) {  // the goal may lie on an edge of the face the walk ended in
      int zeros = 0, shared = 0;
      index_t g = in_face_halfedge_[goal.face];
      std::vector<index_t> corners;
      for (int q = 0; q < 3; ++q, g = in_next_[g])
        if (goal.bary[in_slot_[g]] > 0) corners.push_back(in_origin_[g]); else ++zeros;
      g = in_face_halfedge_[w.last_face];
      for (int q = 0; q < 3; ++q, g = in_next_[g])
        if (std::find(corners.begin(), corners.end(), in_origin_[g]) != corners.end()) ++shared;
      near = zeros >= 1 && shared == static_cast<int>(corners.size());
    }
  }
  out.insert(out.end(), w.crossings.begin(), w.crossings.end());
  *reached = near;
  out.push_back(input_vertex(target));
  return out;
}

// A straight walk over the input faces, laid out in 2D one after another (lengths only).
SignpostTriangulation::Walk SignpostTriangulation::walk_input(index_t v, double angle, double distance) const {
  auto in_len = [&](index_t h) { return in_length_[edge(h)]; };
  auto in_prev = [&](index_t h) { return in_next_[in_next_[h]]; };
  auto in_corner = [&](index_t h) { return triangle_angle(in_len(h), in_len(in_prev(h)), in_len(in_next_[h])); };
  index_t hs[3];
  Vec2 pos[3], x{0, 0}, d;
  int entry = -1;  // the side (index into hs) the walk came in through; -1: leave by the nearest side
  if (v < n_input_vertices_) {  // the input corner at v whose wedge holds the direction
    const index_t ref = in_ref_[v];
    index_t h = ref;
    double start = 0;
    for (std::size_t guard = 0; guard < in_next_.size(); ++guard) {
      const double a = in_corner(h);
      const index_t g = twin(in_prev(h));
      if (angle < start + a || g == ref || in_face_[g] < 0) break;
      start += a;
      h = g;
    }
    hs[0] = h, hs[1] = in_next_[h], hs[2] = in_prev(h);
    const double alpha = in_corner(h);
    pos[0] = {0, 0}, pos[1] = {in_len(h), 0};
    pos[2] = {in_len(hs[2]) * std::cos(alpha), in_len(hs[2]) * std::sin(alpha)};
    d = {std::cos(angle - start), std::sin(angle - start)};
    entry = 3;  // from the corner at hs[0]: out through the opposite side
  } else {  // an inserted vertex: from its location, in its face's standard layout
    const InputPoint& loc = location_[v];
    const index_t h = in_face_halfedge_[loc.face];
    hs[0] = h, hs[1] = in_next_[h], hs[2] = in_prev(h);
    pos[0] = {0, 0}, pos[1] = {in_len(h), 0};
    pos[2] = place_left(pos[0], pos[1], in_len(hs[2]), in_len(hs[1]));
    for (int q = 0; q < 3; ++q) x = x + loc.bary[in_slot_[hs[q]]] * pos[q];
    const double psi = angle_offset_[v] + angle;
    d = {std::cos(psi), std::sin(psi)};
  }
  Walk w;
  double remaining = distance;
  for (std::size_t guard = 0; guard < in_next_.size() + 8; ++guard) {
    int ex = -1;
    if (entry == 3) {
      ex = 1;
    } else if (entry >= 0) {
      const int c = (entry + 2) % 3;
      ex = cross(d, pos[c] - x) >= 0 ? (entry + 1) % 3 : c;
    } else {  // leave by the nearest side the direction points out of
      double best = kInf;
      for (int q = 0; q < 3; ++q) {
        const Vec2 e = pos[(q + 1) % 3] - pos[q];
        const double den = cross(d, e);
        if (!(cross(e, d) < 0)) continue;  // not heading out through this side
        const double s = cross(pos[q] - x, e) / den;
        if (s < best) best = s, ex = q;
      }
      if (ex < 0) ex = 0;
    }
    const Vec2 q0 = pos[ex], e = pos[(ex + 1) % 3] - q0;
    const double den = cross(d, e);
    double s = den != 0 ? cross(q0 - x, e) / den : 0;
    double t = den != 0 ? cross(q0 - x, d) / den : 0;
    t = std::min(std::max(t, 0.0), 1.0);
    s = std::max(s, 0.0);
    if (remaining <= s) {  // ends in this face
      const Vec2 y = x + remaining * d;
      const double area = cross(pos[1] - pos[0], pos[2] - pos[0]);
      w.last_face = in_face_[hs[0]];
      w.end = InputPoint{w.last_face, {0, 0, 0}};
      for (int q = 0; q < 3; ++q) {
        const double b = cross(pos[(q + 2) % 3] - pos[(q + 1) % 3], y - pos[(q + 1) % 3]) / area;
        w.end.bary[in_slot_[hs[q]]] = std::max(b, 0.0);
      }
      const double sum = w.end.bary[0] + w.end.bary[1] + w.end.bary[2];
      for (double& b : w.end.bary) b /= sum;
      const index_t std_h = in_face_halfedge_[w.last_face];
      int q = 0;
      while (q < 3 && hs[q] != std_h) ++q;
      const Vec2 base = pos[(q + 1) % 3] - pos[q];
      w.end_angle = std::atan2(d.y, d.x) - std::atan2(base.y, base.x);
      return w;
    }
    InputPoint p{in_face_[hs[0]], {0, 0, 0}};
    p.bary[in_slot_[hs[ex]]] = 1 - t, p.bary[in_slot_[hs[(ex + 1) % 3]]] = t;
    w.crossings.push_back(p);
    w.crossed.push_back(hs[ex]);
    remaining -= s;
    x = q0 + t * e;
    const index_t g = twin(hs[ex]);
    if (in_face_[g] < 0) {  // left the surface
      w.left_surface = true;
      w.last_face = in_face_[hs[0]];
      w.end = p;
      return w;
    }
    const Vec2 p0 = pos[(ex + 1) % 3], p1 = pos[ex];
    hs[0] = g, hs[1] = in_next_[g], hs[2] = in_prev(g);
    pos[0] = p0, pos[1] = p1, pos[2] = place_left(p0, p1, in_len(hs[2]), in_len(hs[1]));
    entry = 0;
  }
  w.left_surface = true;
  return w;
}

}  // namespace geodesia
