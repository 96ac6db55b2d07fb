// Geodesic paths by back-tracing a distance field: steepest descent of the piecewise-linear field
// from a target to the sources, crossing edges exactly (Kimmel & Sethian 1998, §"back-tracking").
#pragma once
#include <cstdint>
#include <vector>

#include "mesh_connectivity.h"

namespace geodesia {

struct TracePoint {
  index_t face;     // a face containing the point
  double bary[3];   // barycentric coordinates in that face
};

struct BacktraceOptions {
  std::vector<char> source_vertex;  // per vertex: the trace ends on reaching it
  std::vector<index_t> source_faces;            // face-point sources: entering the face ends the trace
  std::vector<TracePoint> source_points;        // ... at this point (parallel to source_faces)
  std::int64_t max_steps = 0;                   // 0: 4 (n_faces + n_vertices)
};

struct BacktraceResult {
  std::vector<TracePoint> points;  // from the target down to the source
  bool reached = false;            // false: stopped in a local minimum or by the step cap
};

// vertices: (n, 3); field: (n,) finite where the trace goes.
BacktraceResult backtrace(const MeshConnectivity& mesh, const double* vertices, const double* field,
                          const TracePoint& start, const BacktraceOptions& options);

}  // namespace geodesia
