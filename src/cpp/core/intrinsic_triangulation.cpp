#include "intrinsic_triangulation.h"

#include <cmath>
#include <deque>

#include "plane_geometry.h"
#include "require.h"

namespace geodesia {
namespace {

inline index_t next_slot(index_t h) { return h - h % 3 + (h % 3 + 1) % 3; }
inline index_t prev_slot(index_t h) { return h - h % 3 + (h % 3 + 2) % 3; }

void check_lengths(const MeshConnectivity& mesh, const double* lengths, std::int64_t n) {
  GEODESIA_REQUIRE(n == mesh.n_edges(), "expected " << mesh.n_edges() << " edge lengths, got " << n);
  for (std::int64_t e = 0; e < n; ++e)
    GEODESIA_REQUIRE(std::isfinite(lengths[e]) && lengths[e] > 0,
                     "edge " << e << " has length " << lengths[e] << "; lengths must be positive");
}

// Cotangent of the corner opposite side c in a triangle with sides a, b, c.
inline double cot_opposite(double a, double b, double c) {
  const double area4 = four_areas(a, b, c);
  if (!(area4 > 0)) return std::nan("");
  return (a * a + b * b - c * c) / area4;
}

// Cot α + cot β of the two corners facing the edge at slot h (h must have a twin).
double cot_sum(const IntrinsicTriangulation& t, index_t h) {
  const index_t g = t.twin[h];
  const double l = t.length[h];
  const double a = cot_opposite(t.length[next_slot(h)], t.length[prev_slot(h)], l);
  const double b = cot_opposite(t.length[next_slot(g)], t.length[prev_slot(g)], l);
  return a + b;
}

}  // namespace

IntrinsicTriangulation intrinsic_from_mesh(const MeshConnectivity& mesh, const double* edge_lengths,
                                           std::int64_t n_lengths) {
  check_lengths(mesh, edge_lengths, n_lengths);
  GEODESIA_REQUIRE(mesh.nonmanifold_edges.empty(), "the mesh has non-manifold edges; use the tufted cover");
  GEODESIA_REQUIRE(mesh.inconsistent_edges.empty(), "the mesh is not consistently oriented; use the tufted cover");
  IntrinsicTriangulation t;
  t.n_vertices = mesh.n_vertices;
  const std::size_t n_slots = mesh.faces.size();
  t.origin.assign(mesh.faces.begin(), mesh.faces.end());
  t.twin.assign(n_slots, -1);
  t.length.resize(n_slots);
  std::vector<index_t> first_slot(mesh.n_edges(), -1);
  for (std::size_t h = 0; h < n_slots; ++h) {
    const index_t e = mesh.face_edges[h];
    t.length[h] = edge_lengths[e];
    if (first_slot[e] < 0) {
      first_slot[e] = static_cast<index_t>(h);
    } else {
      t.twin[h] = first_slot[e];
      t.twin[first_slot[e]] = static_cast<index_t>(h);
    }
  }
  return t;
}

IntrinsicTriangulation tufted_cover(const MeshConnectivity& mesh, const double* edge_lengths,
                                    std::int64_t n_lengths) {
  check_lengths(mesh, edge_lengths, n_lengths);
  IntrinsicTriangulation t;
  t.tufted = true;
  t.n_vertices = mesh.n_vertices;
  const index_t m = mesh.n_faces;
  const std::size_t n_slots = 6 * static_cast<std::size_t>(m);
  t.origin.resize(n_slots);
  t.twin.assign(n_slots, -1);
  t.length.resize(n_slots);
  // Front copy f = (v0, v1, v2); back copy m + f = (v0, v2, v1), whose slot j reverses front slot 2 - j.
  for (index_t f = 0; f < m; ++f) {
    const index_t* v = &mesh.faces[3 * f];
    for (int i = 0; i < 3; ++i) {
      t.origin[3 * f + i] = v[i];
      t.length[3 * f + i] = edge_lengths[mesh.face_edges[3 * f + i]];
    }
    const index_t b = 3 * (m + f);
    t.origin[b + 0] = v[0];
    t.origin[b + 1] = v[2];
    t.origin[b + 2] = v[1];
    for (int j = 0; j < 3; ++j) t.length[b + j] = t.length[3 * f + (2 - j)];
  }
  // Around each edge, glue the copies in a cycle so every cover edge gets exactly two sides.
  for (index_t e = 0; e < mesh.n_edges(); ++e) {
    const index_t begin = mesh.edge_face_offsets[e], end = mesh.edge_face_offsets[e + 1];
    const index_t u = mesh.edges[2 * e];
    auto front_slot = [&](index_t f) {
      for (int i = 0; i < 3; ++i)
        if (mesh.face_edges[3 * f + i] == e) return 3 * f + i;
      return index_t(-1);
    };
    auto back_of = [&](index_t front) { return 3 * (m + front / 3) + (2 - front % 3); };
    index_t cur = front_slot(mesh.edge_faces[begin]);
    for (index_t s = begin; s < end; ++s) {
      const index_t f_next = mesh.edge_faces[s + 1 < end ? s + 1 : begin];
      const index_t front = front_slot(f_next), back = back_of(front);
      // The partner runs opposite to cur: compare the halfedges' origins with u.
      const bool cur_from_u = t.origin[cur] == u;
      const index_t partner = (t.origin[front] == u) != cur_from_u ? front : back;
      t.twin[cur] = partner;
      t.twin[partner] = cur;
      cur = partner == front ? back : front;  // the other copy of that face goes on
    }
  }
  return t;
}

double mollify(IntrinsicTriangulation& t, double delta) {
  GEODESIA_REQUIRE(std::isfinite(delta) && delta >= 0, "mollification delta must be >= 0");
  double eps = 0;
  for (index_t f = 0; f < t.n_faces(); ++f) {
    const double* l = &t.length[3 * f];
    for (int k = 0; k < 3; ++k) eps = std::max(eps, l[k] - l[(k + 1) % 3] - l[(k + 2) % 3] + delta);
  }
  if (eps > 0)
    for (double& l : t.length) l += eps;
  return eps;
}

std::int64_t flip_to_delaunay(IntrinsicTriangulation& t, double tolerance, std::int64_t max_flips) {
  const index_t n_slots = static_cast<index_t>(t.origin.size());
  std::deque<index_t> queue;
  std::vector<char> queued(n_slots, 0);
  for (index_t h = 0; h < n_slots; ++h)
    if (t.twin[h] > h) {
      queue.push_back(h);
      queued[h] = 1;
    }
  std::int64_t flips = 0;
  while (!queue.empty() && flips < max_flips) {
    const index_t h = queue.front();
    queue.pop_front();
    queued[h] = 0;
    const index_t g = t.twin[h];
    if (g < 0 || g / 3 == h / 3) continue;  // boundary, or both sides in one face
    const double cs = cot_sum(t, h);
    if (!(cs < -tolerance)) continue;  // Delaunay (or undecidable): leave it
    // Quad: face A = (h: i->j, hn: j->k, hp: k->i), face B = (g: j->i, gn: i->l, gp: l->j).
    const index_t hn = next_slot(h), hp = prev_slot(h), gn = next_slot(g), gp = prev_slot(g);
    const index_t i = t.origin[h], j = t.origin[g], k = t.origin[hp], l = t.origin[gp];
    // A vertex of degree 1 would be left behind; such edges are not flipped.
    if (t.twin[hn] == gp || t.twin[hp] == gn) continue;
    // New length from the diamond layout: i at the origin, j on +x, k above, l below.
    const double lij = t.length[h], lik = t.length[hp], ljk = t.length[hn], lil = t.length[gn], ljl = t.length[gp];
    const double xk = (lij * lij + lik * lik - ljk * ljk) / (2 * lij);
    const double yk = std::sqrt(std::max(lik * lik - xk * xk, 0.0));
    const double xl = (lij * lij + lil * lil - ljl * ljl) / (2 * lij);
    const double yl = -std::sqrt(std::max(lil * lil - xl * xl, 0.0));
    const double lkl = std::hypot(xk - xl, yk - yl);
    if (!(std::isfinite(lkl) && lkl > 0)) continue;
    (void)i;
    (void)j;
    (void)k;
    (void)l;
    // Rewrite the six slots: A' = (k->l, l->j, j->k), B' = (l->k, k->i, i->l).
    const index_t a = h - h % 3, b = g - g % 3;
    struct Half {
      index_t origin, twin;
      double length;
    };
    const Half old_hn{t.origin[hn], t.twin[hn], t.length[hn]}, old_hp{t.origin[hp], t.twin[hp], t.length[hp]};
    const Half old_gn{t.origin[gn], t.twin[gn], t.length[gn]}, old_gp{t.origin[gp], t.twin[gp], t.length[gp]};
    const index_t old_slot[4] = {hn, hp, gn, gp};
    const index_t new_slot[4] = {a + 2, b + 1, b + 2, a + 1};  // where hn, hp, gn, gp move
    auto moved = [&](index_t s) {
      for (int q = 0; q < 4; ++q)
        if (old_slot[q] == s) return new_slot[q];
      return s;
    };
    const Half olds[4] = {old_hn, old_hp, old_gn, old_gp};
    t.origin[a] = k, t.twin[a] = b, t.length[a] = lkl;
    t.origin[b] = l, t.twin[b] = a, t.length[b] = lkl;
    for (int q = 0; q < 4; ++q) {
      const index_t s = new_slot[q];
      t.origin[s] = olds[q].origin;
      t.length[s] = olds[q].length;
      t.twin[s] = olds[q].twin < 0 ? -1 : moved(olds[q].twin);
    }
    for (int q = 0; q < 4; ++q) {
      const index_t s = new_slot[q];
      if (t.twin[s] >= 0) t.twin[t.twin[s]] = s;
    }
    ++flips;
    for (int q = 0; q < 4; ++q) {
      const index_t s = new_slot[q];
      if (t.twin[s] >= 0 && !queued[s]) {
        queue.push_back(s);
        queued[s] = 1;
      }
    }
  }
  return flips;
}

}  // namespace geodesia
