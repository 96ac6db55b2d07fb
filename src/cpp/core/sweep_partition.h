// Splitting the faces of a mesh in two for a two-thread front propagation from one point.
#pragma once
#include <cstdint>
#include <vector>

#include "mesh_connectivity.h"

namespace geodesia {

// Per face 0 or 1: alternate wedges around an axis through `point`, the axis picked among 13
// directions so that every ring of faces around the point (by straight distance to their
// centroids) is split about evenly — a front from the point then keeps both threads equally busy
// at every distance.
// Only the faces of `component` (the point's: the others are never reached) are weighed.
std::vector<std::uint8_t> split_faces_around(const MeshConnectivity& mesh, const double* positions,
                                             const double point[3], index_t component);

}  // namespace geodesia
