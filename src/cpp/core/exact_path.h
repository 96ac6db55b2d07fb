// Exact shortest paths from the exact solver's arrival data: from a vertex, walk straight back
// along the recorded direction for the recorded length (the segment is straight in the unfolding
// of the faces it crosses, so a straightest-geodesic trace follows it), land on the bend vertex,
// and repeat until the source.
#pragma once
#include <vector>

#include "exact_geodesics.h"
#include "trace_geodesic.h"

namespace geodesia {

// Points from the target back to its source (vertex crossings snapped to the vertex).
std::vector<TraceStep> exact_path(const ExactGeodesicMesh& em, const double* vertices, const double* distance,
                                  const index_t* in_face, const double* in_angle, const double* in_sigma,
                                  const index_t* in_origin, index_t target);

}  // namespace geodesia
