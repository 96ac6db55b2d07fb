// Exact polyhedral geodesic distances by window propagation (continuous Dijkstra), and an
// approximate mode with a guaranteed relative error bound (window merging):
// Chen–Han windows without intersections (Xin & Wang 2009, "ICH"), ordered by their minimum
// distance, pruned by the vertex filter and by the "one angle" rule at each face's apex, with
// pseudo-sources at saddle and boundary vertices (Mitchell, Mount & Papadimitriou 1987;
// Surazhsky et al. 2005). Exact on the piecewise-flat metric given by the edge lengths.
#pragma once
#include <cstdint>
#include <limits>
#include <memory>
#include <vector>

#include "mesh_connectivity.h"

namespace geodesia {

struct ExactSource {
  index_t face;    // for a vertex source: any incident face, with the vertex's one-hot barycentric
  double bary[3];
  index_t label;
};

struct ExactOptions {
  double max_distance = std::numeric_limits<double>::infinity();
  std::vector<index_t> targets;   // stop once their distances are final
  // (n, 3) matching the edge lengths: prunes windows for targets; splits the mesh for threads
  const double* positions = nullptr;
  std::vector<double> target_upper;   // optional, per target: a known path length (upper bound)
  std::int64_t max_windows = 0;   // 0: 400 × n_faces; beyond, std::runtime_error (never hang)
  // > 0: the approximate mode — overlapping or abutting windows on one half-edge merge into one
  // with a virtual source (Surazhsky et al. 2005, §4) while their carried error bound ξ stays
  // ≤ epsilon/(1+epsilon) × the window's distance, so every result is within epsilon relative.
  double epsilon = 0;
  // 2: a full sweep (no targets, no max_distance) runs on two threads, each propagating
  // the windows of one half of the mesh (split by a plane through the first source; positions
  // needed). Same distances (to round-off: the windows that carry them may differ).
  int threads = 1;
};

struct ExactResult {
  std::vector<double> distance;  // inf where unreachable
  std::vector<index_t> label;
  std::int64_t windows = 0;      // windows propagated
  std::int64_t max_queue = 0;    // peak queue size
  std::int64_t merges = 0;       // window merges (approximate mode)
  int threads = 1;               // threads that ran the sweep
  // Per vertex, how its shortest path arrives (for `exact_path`): the face and the direction back
  // along the path (angle in the frame of the face's half-edge leaving the vertex), the distance at
  // the path's last bend and that bend's vertex (-1: the source point).
  std::vector<index_t> in_face;
  std::vector<double> in_angle, in_sigma;
  std::vector<index_t> in_origin;
};

// Precomputed half-edge geometry of an edge-manifold, consistently oriented mesh.
class ExactGeodesicMesh {
 public:
  // vertex_order / face_order (both or neither): the numbering the sweeps run in, for cache
  // locality — inner vertex k is the caller's vertex vertex_order[k], inner face g the caller's
  // face face_order[g] with its corners in the same order. Everything a caller passes or gets
  // back (exact_geodesics, exact_path) is in the caller's numbering.
  ExactGeodesicMesh(const MeshConnectivity& mesh, const double* edge_lengths, std::int64_t n_lengths,
                    const index_t* vertex_order = nullptr, const index_t* face_order = nullptr);

  struct HalfEdge {
    double length;       // |AB|
    double cx, cy;       // apex C in the frame A = (0, 0), B = (length, 0), face at y > 0
    index_t twin;        // -1 on the boundary
    index_t vertex[3];   // A, B, C (here, not only in the face list: a window reads one record)
    // A zero-area face (its apex is set on the line, cy = 0 exactly): windows do not cross it.
    bool degenerate() const { return cy == 0; }
  };
  const MeshConnectivity& user;  // the caller's numbering (paths are traced on it)
  // Renumbering (empty: none): the caller's index of each inner vertex / face, and the inverses.
  std::vector<index_t> vertex_user, face_user, vertex_inner, face_inner;

 private:
  std::unique_ptr<MeshConnectivity> renumbered_;  // the inner connectivity, when renumbered

 public:
  // The inner numbering's connectivity: when renumbered, only faces, vertex -> faces and face
  // components (what the sweeps read).
  const MeshConnectivity& mesh;
  std::vector<HalfEdge> half_edges;     // 3 per face: slot 3f + i runs corner i -> i + 1
  std::vector<char> pseudo_source;      // saddle (Θ > 2π + 1e-6) or boundary vertices
  double scale = 1;                     // mean edge length (tolerances are relative to it)
  // Per vertex, its faces in counter-clockwise order (from the boundary for boundary vertices):
  // fan_faces[k] is a face, fan_start[k] the angle (around the vertex) where it begins.
  std::vector<index_t> fan_offsets, fan_faces;
  std::vector<double> fan_start;
  std::vector<double> total_angle;      // Θ(v)
  std::vector<char> single_fan;         // the faces around v form one fan (manifold vertex)
  std::vector<double> corner_angle;     // 3 per face
  std::int64_t n_degenerate = 0;        // folded zero-area faces (not crossed)

  // The fan angle of the direction at angle beta inside face f at v (NaN when f is not in v's fan).
  double fan_angle(index_t v, index_t f, double beta) const;
  // Whether v's fan is open: v lies on the boundary (its first face has no clockwise neighbour).
  bool fan_is_open(index_t v) const;

  index_t inner_vertex(index_t v) const { return vertex_inner.empty() ? v : vertex_inner[v]; }
  index_t inner_face(index_t f) const { return face_inner.empty() ? f : face_inner[f]; }
  index_t user_face(index_t g) const { return face_user.empty() ? g : face_user[g]; }
};

ExactResult exact_geodesics(const ExactGeodesicMesh& em, const std::vector<ExactSource>& sources,
                            const ExactOptions& options);

}  // namespace geodesia
