#include "virtual_source.h"

#include <algorithm>
#include <cmath>

#include "require.h"
#include "zeroed_pages.h"

#if defined(__GNUC__)
#define GEODESIA_INLINE __attribute__((always_inline))
#else
#define GEODESIA_INLINE
#endif

namespace geodesia {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Probe weights λ of the published method (its supplemental material; fitted once by its
// authors, used here as constants), indexed by three shape tests of the entered face.
constexpr double kProbe[8] = {1.0, 0.726, 0.0636, 0.0516, 0.569, 0.0448, 0.0612, 0.718};

struct FaceState {
  double sigma = kInf;          // distance travelled to the virtual source
  double delta = kInf;          // estimate at the centroid (the priority)
  double q[3] = {-1, -1, -1};   // squared distance from the virtual source to each corner
  bool behind[3] = {false, false, false};  // per side i (corner i -> i+1): the source lies beyond it
  index_t label = -1;
};

}  // namespace

VirtualSourceMesh::Unfolded VirtualSourceMesh::unfold(double l, double lap, double lbp) {
  Unfolded u;
  u.px = (l * l + lap * lap - lbp * lbp) / (2 * l);
  u.py = std::sqrt(std::max(lap * lap - u.px * u.px, 0.0));
  const double cx = (l + u.px) / 3, cy = u.py / 3;
  const double emax = std::max({l, lap, lbp}), emin = std::min({l, lap, lbp});
  const int index = (emax > 5.14 * l) + 2 * (emax > 4.21 * emin) + 4 * (u.py < 0.504 * l);
  const double lambda = kProbe[index];
  u.bx = (1 - lambda) * u.px + lambda * cx;
  u.by = (1 - lambda) * u.py + lambda * cy;
  return u;
}

VirtualSourceMesh::VirtualSourceMesh(const MeshConnectivity& m, const double* edge_lengths, std::int64_t n_lengths)
    : mesh(m) {
  GEODESIA_REQUIRE(n_lengths == m.n_edges(), "expected " << m.n_edges() << " edge lengths, got " << n_lengths);
  for (std::int64_t e = 0; e < n_lengths; ++e) {
    GEODESIA_REQUIRE(std::isfinite(edge_lengths[e]) && edge_lengths[e] >= 0, "edge " << e << " has length " << edge_lengths[e]);
    longest_edge = std::max(longest_edge, edge_lengths[e]);
  }
  component_faces.assign(2 * static_cast<std::size_t>(m.n_components), -1);
  for (index_t f = m.n_faces - 1; f >= 0; --f) component_faces[2 * m.face_component[f]] = f;
  for (index_t f = 0; f < m.n_faces; ++f) component_faces[2 * m.face_component[f] + 1] = f;
  faces.resize(m.n_faces);
  for (index_t f = 0; f < m.n_faces; ++f) {
    Face& face = faces[f];
    for (int i = 0; i < 3; ++i) {
      face.vertex[i] = m.faces[3 * f + i];
      face.side[i] = edge_lengths[m.face_edges[3 * f + i]];
      mean_side += face.side[i];
    }
    for (int i = 0; i < 3; ++i) {
      const index_t e = m.face_edges[3 * f + i];
      const index_t count = m.edge_face_offsets[e + 1] - m.edge_face_offsets[e];
      face.neighbor[i] = count == 1 ? -1 : count == 2 ? 0 : -2;
      face.apex[i] = face.corner_a[i] = -1;
      if (count != 2) continue;
      const index_t g0 = m.edge_faces[m.edge_face_offsets[e]], g1 = m.edge_faces[m.edge_face_offsets[e] + 1];
      const index_t g = g0 == f ? g1 : g0;
      face.neighbor[i] = g;
      for (int j = 0; j < 3; ++j) {
        const index_t v = m.faces[3 * g + j];
        if (v == face.vertex[i]) face.corner_a[i] = static_cast<std::int8_t>(j);
        else if (v != face.vertex[(i + 1) % 3]) face.apex[i] = static_cast<std::int8_t>(j);
      }
    }
  }
  mean_side = m.n_faces > 0 ? mean_side / (3.0 * m.n_faces) : 0;
  std::vector<std::uint8_t> is_bowtie(m.n_vertices, 0);
  for (index_t v : m.nonmanifold_vertices) is_bowtie[v] = 1;
  for (index_t f = 0; f < m.n_faces; ++f) {
    Face& face = faces[f];
    for (int i = 0; i < 3; ++i) face.bowtie |= static_cast<std::uint8_t>(is_bowtie[face.vertex[i]] << i);
    for (int i = 0; i < 3; ++i) {
      face.across[i] = Unfolded{0, 0, 0, 0};
      if (face.neighbor[i] < 0 || !(face.side[i] > 0)) continue;
      const Face& g = faces[face.neighbor[i]];
      const int ga = face.corner_a[i], gp = face.apex[i], gb = 3 - ga - gp;
      face.across[i] = unfold(face.side[i], g.side_between(ga, gp), g.side_between(gb, gp));
    }
  }
}

VirtualSourceResult virtual_source_propagation(const VirtualSourceMesh& vm, const std::vector<VirtualSourceVertex>& vertices,
                                               const std::vector<VirtualSourceSeed>& face_seeds,
                                               const VirtualSourceOptions& options) {
  const MeshConnectivity& m = vm.mesh;
  GEODESIA_REQUIRE(!(options.max_distance < 0), "max_distance must be >= 0");
  const index_t nf = m.n_faces;
  // Buckets one mean side wide, first in first out inside each, faces pushed again when they
  // improve (stale entries skipped): the published reference code's rounds, as a bucket queue
  // (its two lists, one round each, cost ogre 4× the expansions: where edges are longer than the
  // round, a round is a breadth-first layer). Against a radix heap ordered to 1e-7 of the longest
  // edge: 0.75-0.9x the time at 1-5 % more expansions, and the mean relative error beyond 5 % of
  // the largest distance 0.348 -> 0.296 % on the macaque, 0.254 -> 0.207 % on fertility, the
  // other shared meshes within 0.01 % (the order decides which virtual source a face keeps;
  // half or twice the width gave the macaque 0.32 and 0.34 %).
  // (A local, moved in and out of the mesh's cache: as a reference it ran 15 % slower — the
  // compiler must then assume the state writes may touch it.)
  std::unique_lock<std::mutex> cached(vm.queue_mutex, std::try_to_lock);
  BucketQueue<index_t> heap;
  if (cached.owns_lock()) heap = std::move(vm.queue);
  // Not below a thousandth of the longest edge: a mesh mixing scales (a small component of many
  // tiny faces beside the source's) would otherwise walk up to diameter / width empty buckets.
  // (The shared meshes' longest edge is 2.5-12.5 mean sides: no change there.)
  const double width = std::max({vm.mean_side, vm.longest_edge / 1024, 1e-300});
  heap.reset(width, 3 * vm.longest_edge / width);  // a step raises a key by under two longest edges

  // Centroid distance from squared corner distances: |c − S|² = mean q − (ℓ0² + ℓ1² + ℓ2²)/9.
  auto centroid_distance = [&](index_t f, const double q[3]) {
    const double* l = vm.faces[f].side;
    const double v = (q[0] + q[1] + q[2]) / 3 - (l[0] * l[0] + l[1] * l[1] + l[2] * l[2]) / 9;
    return std::sqrt(std::max(v, 0.0));
  };

  // A source at vertex v: squared distances from corner c of face f (at v) to f's corners.
  auto from_corner = [&](index_t f, int c, double q[3]) {
    const double* side = vm.faces[f].side;  // side i joins corners i and i + 1
    q[c] = 0;
    q[(c + 1) % 3] = side[c] * side[c];
    q[(c + 2) % 3] = side[(c + 2) % 3] * side[(c + 2) % 3];
  };
  // The seeds in label order: face seeds as given, vertex sources expanded over their faces.
  std::vector<VirtualSourceSeed> seeds;
  seeds.reserve(face_seeds.size() + 8 * vertices.size());
  for (std::size_t i = 0, j = 0; i < vertices.size() || j < face_seeds.size();) {
    if (j < face_seeds.size() && (i == vertices.size() || face_seeds[j].label < vertices[i].label)) {
      seeds.push_back(face_seeds[j++]);
      continue;
    }
    const VirtualSourceVertex& v = vertices[i++];
    GEODESIA_REQUIRE(v.vertex >= 0 && v.vertex < m.n_vertices, "source vertex " << v.vertex << " is out of range");
    for (index_t k = m.vertex_face_offsets[v.vertex]; k < m.vertex_face_offsets[v.vertex + 1]; ++k) {
      const index_t f = m.vertex_faces[k];
      VirtualSourceSeed s{f, {0, 0, 0}, v.label};
      from_corner(f, corner_of(m, f, v.vertex), s.sq_dist);
      seeds.push_back(s);
    }
  }
  // States for the faces of the seeded components only (the front never leaves them): the span
  // of their face ranges — one range each in the locality order, which groups the components
  // (ogre's source component holds 42 % of its faces, each hemisphere of the macaque half).
  index_t lo = nf, hi = -1;
  for (const VirtualSourceSeed& s : seeds) {
    GEODESIA_REQUIRE(s.face >= 0 && s.face < nf, "seed face " << s.face << " is out of range");
    const index_t c = m.face_component[s.face];
    lo = std::min(lo, vm.component_faces[2 * c]), hi = std::max(hi, vm.component_faces[2 * c + 1]);
  }
  if (hi < lo) lo = 0, hi = -1;
  std::vector<FaceState> span;
  assign_on_huge_pages(span, static_cast<std::size_t>(hi - lo + 1), FaceState{});  // 48 bytes a face
  auto state = [&span, lo](index_t f) -> FaceState& { return span[f - lo]; };
  for (const VirtualSourceSeed& s : seeds) {
    for (double q : s.sq_dist) GEODESIA_REQUIRE(std::isfinite(q) && q >= 0, "seed distance " << q << " is invalid");
    FaceState& fs = state(s.face);
    const double delta = centroid_distance(s.face, s.sq_dist);
    if (delta < fs.delta) {
      fs.sigma = 0;
      fs.delta = delta;
      for (int i = 0; i < 3; ++i) fs.q[i] = s.sq_dist[i], fs.behind[i] = false;
      fs.label = s.label;
      heap.push(delta, s.face);
    }
  }

  // Faces are ordered by their centroid estimate: a vertex within max_distance can sit on a face
  // whose centroid is up to one edge length farther.
  const double stop = options.max_distance + vm.longest_edge;
  for (index_t t : options.targets) GEODESIA_REQUIRE(t >= 0 && t < m.n_vertices, "target " << t << " is out of range");
  VirtualSourceResult r;
  r.distance.assign(m.n_vertices, kInf);
  r.label.assign(m.n_vertices, -1);
  bool stopped = false;  // by max_distance or targets: faces reached but not expanded remain
  std::uint64_t pops = 0;
  // The same bound for targets, on their current (upper-bound) distances: checked at every pop for
  // a few targets, every 256 pops for many.
  auto targets_final = [&](double key) {
    if (options.targets.empty() || (options.targets.size() > 8 && (++pops & 255) != 0)) return false;
    double farthest = 0;
    for (index_t t : options.targets) farthest = std::max(farthest, r.distance[t]);
    return key > farthest + vm.longest_edge;
  };

  // A bow-tie vertex joins fans that share no edge: the front crosses between them there, as a
  // source at the vertex for every face around it (a bend, as at any vertex).
  auto seed_around = [&](index_t v, double d, index_t label) {
    for (index_t k = m.vertex_face_offsets[v]; k < m.vertex_face_offsets[v + 1]; ++k) {
      const index_t g = m.vertex_faces[k];
      FaceState next;
      next.sigma = d;
      from_corner(g, corner_of(m, g, v), next.q);
      next.delta = d + centroid_distance(g, next.q);
      next.label = label;
      if (!(next.delta < state(g).delta)) continue;
      state(g) = next;
      heap.push(next.delta, g);
    }
  };
  // Labels are only worth their writes when the sources carry different ones (filled in after).
  const index_t only_label = !vertices.empty() ? vertices.front().label : !face_seeds.empty() ? face_seeds.front().label : -1;
  bool track_labels = false;
  for (const VirtualSourceVertex& v : vertices) track_labels = track_labels || v.label != only_label;
  for (const VirtualSourceSeed& s : face_seeds) track_labels = track_labels || s.label != only_label;
  auto offer_corners = [&](const FaceState& fs, const VirtualSourceMesh::Face& face, bool expanding) {
    for (int i = 0; i < 3; ++i) {
      if (fs.q[i] < 0) continue;
      const index_t v = face.vertex[i];
      const double d = fs.sigma + std::sqrt(fs.q[i]);
      if (!(d < r.distance[v])) continue;
      r.distance[v] = d;
      if (track_labels) r.label[v] = fs.label;
      if (expanding && (face.bowtie >> i & 1)) seed_around(v, d, fs.label);
    }
  };
  while (!heap.empty()) {
    const auto [key, f] = heap.pop();
#if defined(__GNUC__)
    // The next face's record spans three cache lines (its neighbours' unfoldings included), and
    // its state one more: fetch them all while this face is worked on.
    if (const index_t* next = heap.likely_next()) {
      const char* rec = reinterpret_cast<const char*>(vm.faces.data() + *next);
      for (std::size_t b = 0; b < sizeof(VirtualSourceMesh::Face); b += 64) __builtin_prefetch(rec + b);
      __builtin_prefetch(&state(*next));
    }
#endif
    const FaceState from = state(f);
    if (key != from.delta) continue;  // improved since: a later entry holds it
    // By the bucket's level, not the face's key: a later face in this bucket may have a lower key.
    if (heap.level() > stop || targets_final(heap.level())) {
      stopped = true;
      break;
    }
    ++r.expansions;
    const VirtualSourceMesh::Face& face = vm.faces[f];
    // The corners' distances now, while the state is at hand: a full sweep expands every face
    // in its final state (an improved face is queued again), so no pass over all the faces'
    // states is left to do (6-8 % on ogre). A face expanded twice offers both states' corner
    // values, a valid path each: a few vertices come out lower than the final state alone gave
    // (22 of ogre's 26k, by ≤ 7e-4 of the largest distance, the mean error unchanged).
    offer_corners(from, face, true);
    for (int i = 0; i < 3; ++i) {  // across side i: A = corner i, B = corner i + 1
      const double l = face.side[i];
      const double qa = from.q[i], qb = from.q[(i + 1) % 3];
      if (!(l > 0) || qa < 0 || qb < 0 || face.neighbor[i] == -1) continue;
      // The source in the side's frame: A = (0, 0), B = (l, 0), S = (sx, -sy) below the axis.
      const double sx = (l * l + qa - qb) / (2 * l);
      const double sy = std::sqrt(std::max(qa - sx * sx, 0.0));
      // Relax neighbour g (its corners ga, gb on the side, gp the apex), unfolded as `across`.
      auto relax = [&](index_t g, int ga, int gb, int gp, const VirtualSourceMesh::Unfolded& across) GEODESIA_INLINE {
        const double px = across.px, py = across.py;
        const double cx = (l + px) / 3, cy = py / 3;
        // Any path from S to G's centroid is at least the straight one: when even that does not
        // improve G, skip the bend test and its roots (most relaxations end here).
        const double slack = state(g).delta - from.sigma;
        if (slack < kInf && slack * slack < ((cx - sx) * (cx - sx) + (cy + sy) * (cy + sy)) * (1 - 1e-12)) return;
        // Does the straight line from S stay visible through A–B, or bend at A or B?
        int bend = -1;  // -1 keep, 0 at A, 1 at B
        if (from.behind[i]) {
          const double via_a = std::sqrt(sx * sx + sy * sy) + std::sqrt(cx * cx + cy * cy);
          const double via_b = std::sqrt((sx - l) * (sx - l) + sy * sy) + std::sqrt((cx - l) * (cx - l) + cy * cy);
          bend = via_a <= via_b ? 0 : 1;
        } else {
          const double bx = across.bx, by = across.by;
          const double xs = (by + sy) > 0 ? (sx * by + bx * sy) / (by + sy) : sx;
          if (xs < 0) bend = 0; else if (xs > l) bend = 1;
        }
        FaceState next;
        next.label = from.label;
        if (bend < 0) {
          next.sigma = from.sigma;
          next.q[ga] = qa;
          next.q[gb] = qb;
          next.q[gp] = (px - sx) * (px - sx) + (py + sy) * (py + sy);
          next.delta = from.sigma + std::sqrt((cx - sx) * (cx - sx) + (cy + sy) * (cy + sy));
          if (!(next.delta < state(g).delta)) return;
          // G's other sides: is S strictly beyond the line A–P or B–P (away from G)?
          auto beyond = [&](double x0, double y0, double x1, double y1, double ox, double oy) {
            const double cs = (x1 - x0) * (-sy - y0) - (y1 - y0) * (sx - x0);  // S relative to the line
            const double co = (x1 - x0) * (oy - y0) - (y1 - y0) * (ox - x0);   // G's third corner
            return cs * co < 0;
          };
          const bool beyond_ap = beyond(0, 0, px, py, l, 0), beyond_bp = beyond(l, 0, px, py, 0, 0);
          for (int j = 0; j < 3; ++j) {
            const int j1 = (j + 1) % 3;
            if ((j == ga && j1 == gp) || (j == gp && j1 == ga)) next.behind[j] = beyond_ap;
            if ((j == gb && j1 == gp) || (j == gp && j1 == gb)) next.behind[j] = beyond_bp;
          }
        } else {
          const double kx = bend == 0 ? 0 : l;
          next.sigma = from.sigma + std::sqrt((sx - kx) * (sx - kx) + sy * sy);
          next.q[bend == 0 ? ga : gb] = 0;
          next.q[bend == 0 ? gb : ga] = l * l;
          next.q[gp] = (px - kx) * (px - kx) + py * py;
          next.delta = next.sigma + std::sqrt((cx - kx) * (cx - kx) + cy * cy);
          if (!(next.delta < state(g).delta)) return;
        }
        state(g) = next;
        heap.push(next.delta, g);  // a face may improve again after expansion
      };
      if (face.neighbor[i] >= 0) {
        const int ga = face.corner_a[i], gp = face.apex[i];
        relax(face.neighbor[i], ga, 3 - ga - gp, gp, face.across[i]);
        continue;
      }
      // A non-manifold side: every other face on the edge, unfolded here.
      const index_t va = face.vertex[i], vb = face.vertex[(i + 1) % 3];
      const index_t e = m.face_edges[3 * f + i];
      for (index_t k = m.edge_face_offsets[e]; k < m.edge_face_offsets[e + 1]; ++k) {
        const index_t g = m.edge_faces[k];
        if (g == f) continue;
        const VirtualSourceMesh::Face& gface = vm.faces[g];
        int ga = -1, gb = -1, gp = -1;
        for (int j = 0; j < 3; ++j) {
          const index_t v = gface.vertex[j];
          if (v == va) ga = j; else if (v == vb) gb = j; else gp = j;
        }
        if (ga < 0 || gb < 0 || gp < 0) continue;
        relax(g, ga, gb, gp, VirtualSourceMesh::unfold(l, gface.side_between(ga, gp), gface.side_between(gb, gp)));
      }
    }
  }

  if (cached.owns_lock()) vm.queue = std::move(heap);
  for (index_t f = lo; f <= hi && stopped; ++f)  // what a stopped front reached but did not expand
    if (std::isfinite(state(f).sigma)) offer_corners(state(f), vm.faces[f], false);
  if (!track_labels)
    for (index_t v = 0; v < m.n_vertices; ++v)
      if (r.distance[v] < kInf) r.label[v] = only_label;
  // A vertex source with no face around it (an unreferenced vertex) is at 0 from itself only.
  for (const VirtualSourceVertex& v : vertices)
    if (m.vertex_face_offsets[v.vertex] == m.vertex_face_offsets[v.vertex + 1] && r.label[v.vertex] < 0)
      r.distance[v.vertex] = 0, r.label[v.vertex] = v.label;
  for (index_t v = 0; v < m.n_vertices; ++v)
    if (r.distance[v] > options.max_distance) r.distance[v] = kInf, r.label[v] = -1;
  return r;
}

}  // namespace geodesia
