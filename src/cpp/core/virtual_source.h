// Geodesic distance by virtual source propagation (Trettner, Bommes & Kobbelt, SGP 2021):
// a Dijkstra-like, label-correcting front over faces, each face carrying one unfolded virtual
// source (the last bending point of its path) instead of MMP's window lists.
#pragma once
#include <cstdint>
#include <limits>
#include <mutex>
#include <vector>

#include "bucket_queue.h"
#include "mesh_connectivity.h"

namespace geodesia {

struct VirtualSourceSeed {
  index_t face;       // the seed face
  double sq_dist[3];  // squared distances from the source point to the face's corners
  index_t label;
};

struct VirtualSourceVertex {  // a source at a vertex: it seeds every face around it
  index_t vertex;
  index_t label;
};

struct VirtualSourceOptions {
  double max_distance = std::numeric_limits<double>::infinity();
  // Stop once these vertices are final: when the front's level (its bucket of faces' centroid
  // estimates) passes the farthest of their distances by the longest edge, no face left can
  // lower them.
  std::vector<index_t> targets;
};

struct VirtualSourceResult {
  std::vector<double> distance;  // per vertex; inf where not reached
  std::vector<index_t> label;
  std::int64_t expansions = 0;   // faces expanded (a face can improve more than once)
};

// Per-face geometry for the propagation, built once: side lengths and, across each side, the
// neighbouring face and which of its corners is the apex (the one off the shared side).
class VirtualSourceMesh {
 public:
  VirtualSourceMesh(const MeshConnectivity& mesh, const double* edge_lengths, std::int64_t n_lengths);

  // The neighbour across a side, unfolded into the side's frame: A = corner i at (0, 0), B =
  // corner i + 1 at (l, 0), its apex P = (px, py) with py ≥ 0, and the probe point (bx, by)
  // between P and its centroid that decides whether a path bends (the published λ per shape).
  struct Unfolded {
    double px, py, bx, by;
  };
  struct Face {
    index_t vertex[3];
    double side[3];          // side i joins corner i and i + 1
    index_t neighbor[3];     // across side i: the other face; -1 boundary; -2 non-manifold
    std::int8_t apex[3];     // the neighbour's corner off side i
    std::int8_t corner_a[3]; // the neighbour's corner at vertex[i]
    std::uint8_t bowtie = 0; // bit i: vertex[i] joins several fans (paths pass between them there)
    // Manifold sides only: kept here so that expanding a face never reads its neighbours'
    // records (those loads were a third of the propagation time).
    Unfolded across[3];
    double side_between(int x, int y) const { return (x + 1) % 3 == y ? side[x] : side[y]; }
  };
  // Unfold a triangle on a side of length l with sides lap (A–P) and lbp (B–P).
  static Unfolded unfold(double l, double lap, double lbp);
  const MeshConnectivity& mesh;
  std::vector<Face> faces;
  std::vector<index_t> component_faces;  // per component, its first and last face
  double longest_edge = 0;
  double mean_side = 0;  // over the faces' sides: the front's bucket width (see the propagation)
  // The front's queue, kept between queries: regrowing its buckets' buffers each time cost 4 %
  // of a query on the small meshes. One query at a time takes it; a concurrent one makes its own.
  mutable std::mutex queue_mutex;
  mutable BucketQueue<index_t> queue;
};

// Vertex sources seed each face around them (0 at the vertex, the squared sides from it at the
// other corners; one with no face is at 0 from itself only); `seeds` are face seeds (face
// points). Both are taken in label order, merged.
VirtualSourceResult virtual_source_propagation(const VirtualSourceMesh& vm, const std::vector<VirtualSourceVertex>& vertices,
                                               const std::vector<VirtualSourceSeed>& seeds,
                                               const VirtualSourceOptions& options);

}  // namespace geodesia
