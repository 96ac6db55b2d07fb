// Straightest geodesics (Polthier & Schmies 1998): walk a straight line across faces, unfolding
// each neighbour into the current face's plane; through a vertex, leave so that the angles on both
// sides are equal (half the vertex's total angle). The exponential map is a trace of length |v|.
#pragma once
#include <cstdint>
#include <vector>

#include "mesh_connectivity.h"

namespace geodesia {

struct TraceOptions {
  double length = 0;
  std::int64_t max_steps = 0;  // 0: 8 (n_faces + 10)
};

struct TraceStep {
  index_t face;
  double bary[3];
};

struct TraceOutput {
  std::vector<TraceStep> points;  // start, every edge/vertex crossing, end
  double length = 0;              // length travelled
  bool hit_boundary = false;
  double end_direction[3] = {0, 0, 0};  // unit direction at the end, in 3D
};

// The face around vertex v whose corner wedge holds the 3D direction (projected onto each incident
// face's plane; the best fit when none holds it exactly); -1 for an unreferenced vertex.
index_t vertex_start_face(const MeshConnectivity& mesh, const double* vertices, index_t v, const double direction[3]);

// vertices (n, 3); the start is (face, barycentric); direction a 3D vector (projected onto the
// start face's plane; its length is ignored).
TraceOutput trace_geodesic(const MeshConnectivity& mesh, const double* vertices, const TraceStep& start,
                           const double direction[3], const TraceOptions& options);

}  // namespace geodesia
