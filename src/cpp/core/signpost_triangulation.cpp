#include "signpost_triangulation.h"

#include <algorithm>
#include <cmath>

#include "plane_geometry.h"
#include "require.h"

namespace geodesia {
namespace {

constexpr double kPi = 3.14159265358979323846;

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
  in_length_ = length_;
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
  logging_ = true;
}

void SignpostTriangulation::rollback() {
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

InputPoint SignpostTriangulation::input_vertex(index_t v) const {
  const index_t h = in_ref_[v];
  InputPoint p{in_face_[h], {0, 0, 0}};
  p.bary[in_slot_[h]] = 1;
  return p;
}

std::vector<InputPoint> SignpostTriangulation::trace_to_input(index_t h, bool* reached) const {
  std::vector<InputPoint> out{input_vertex(origin(h))};
  if (input_edge_[edge(h)]) {
    out.push_back(input_vertex(dest(h)));
    *reached = true;
    return out;
  }
  walk_input(origin(h), signpost_[h], length_[edge(h)], dest(h), out, reached);
  return out;
}

// A straight walk over the input faces, laid out in 2D one after another (lengths only).
void SignpostTriangulation::walk_input(index_t v, double angle, double distance, index_t target,
                                       std::vector<InputPoint>& out, bool* reached) const {
  auto in_len = [&](index_t h) { return in_length_[edge(h)]; };
  auto in_prev = [&](index_t h) { return in_next_[in_next_[h]]; };
  auto in_corner = [&](index_t h) { return triangle_angle(in_len(h), in_len(in_prev(h)), in_len(in_next_[h])); };
  // The input corner at v whose wedge holds the direction.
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
  index_t hs[3] = {h, in_next_[h], in_prev(h)};
  const double alpha = in_corner(h);
  Vec2 pos[3] = {{0, 0}, {in_len(h), 0}, {in_len(hs[2]) * std::cos(alpha), in_len(hs[2]) * std::sin(alpha)}};
  const double psi = angle - start;
  const Vec2 d{std::cos(psi), std::sin(psi)};
  Vec2 x{0, 0};
  int entry = -1;  // the side (index into hs) the walk came in through; -1 at the start corner
  double remaining = distance;
  std::vector<index_t> crossed;
  auto emit = [&](const double b[3]) {
    InputPoint p{in_face_[hs[0]], {0, 0, 0}};
    for (int q = 0; q < 3; ++q) p.bary[in_slot_[hs[q]]] = b[q];
    out.push_back(p);
  };
  for (std::size_t guard = 0; guard < in_next_.size() + 8; ++guard) {
    int ex;
    if (entry < 0) {
      ex = 1;
    } else {
      const int c = (entry + 2) % 3;
      ex = cross(d, pos[c] - x) >= 0 ? (entry + 1) % 3 : c;
    }
    const Vec2 q0 = pos[ex], e = pos[(ex + 1) % 3] - q0;
    const double den = cross(d, e);
    double s = den != 0 ? cross(q0 - x, e) / den : 0;
    double t = den != 0 ? cross(q0 - x, d) / den : 0;
    t = std::min(std::max(t, 0.0), 1.0);
    s = std::max(s, 0.0);
    if (remaining <= s) break;  // ends in this face
    double b[3] = {0, 0, 0};
    b[ex] = 1 - t, b[(ex + 1) % 3] = t;
    emit(b);
    crossed.push_back(hs[ex]);
    remaining -= s;
    x = q0 + t * e;
    const index_t g = twin(hs[ex]);
    if (in_face_[g] < 0) break;  // left the surface
    const Vec2 p0 = pos[(ex + 1) % 3], p1 = pos[ex];
    hs[0] = g, hs[1] = in_next_[g], hs[2] = in_prev(g);
    pos[0] = p0, pos[1] = p1, pos[2] = place_left(p0, p1, in_len(hs[2]), in_len(hs[1]));
    entry = 0;
  }
  // Crossings of edges at the target happen only numerically, right at the end: drop them.
  while (!crossed.empty() && (in_origin_[crossed.back()] == target || in_origin_[twin(crossed.back())] == target)) {
    crossed.pop_back();
    out.pop_back();
  }
  const index_t last_face = crossed.empty() ? in_face_[h] : in_face_[twin(crossed.back())];
  bool near = false;
  if (last_face >= 0) {
    index_t g = crossed.empty() ? h : twin(crossed.back());
    for (int q = 0; q < 3; ++q, g = in_next_[g]) near = near || in_origin_[g] == target;
  }
  *reached = near;
  out.push_back(input_vertex(target));
}

}  // namespace geodesia
