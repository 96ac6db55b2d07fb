// Geodesic distance by virtual source propagation (Trettner, Bommes & Kobbelt, SGP 2021):
// a Dijkstra-like, label-correcting front over faces, each face carrying one unfolded virtual
// source (the last bending point of its path) instead of MMP's window lists.
#pragma once
#include <cstdint>
#include <limits>
#include <vector>

#include "mesh_connectivity.h"

namespace geodesia {

struct VirtualSourceSeed {
  index_t face;       // the seed face
  double sq_dist[3];  // squared distances from the source point to the face's corners
  index_t label;
};

struct VirtualSourceOptions {
  double max_distance = std::numeric_limits<double>::infinity();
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

  struct Face {
    index_t vertex[3];
    double side[3];          // side i joins corner i and i + 1
    index_t neighbor[3];     // across side i: the other face; -1 boundary; -2 non-manifold
    std::int8_t apex[3];     // the neighbour's corner off side i
    std::int8_t corner_a[3]; // the neighbour's corner at vertex[i]
  };
  const MeshConnectivity& mesh;
  std::vector<Face> faces;
  double longest_edge = 0;
};

// Vertex sources are given as seeds on each incident face.
VirtualSourceResult virtual_source_propagation(const VirtualSourceMesh& vm, const std::vector<VirtualSourceSeed>& seeds,
                                               const VirtualSourceOptions& options);

}  // namespace geodesia
