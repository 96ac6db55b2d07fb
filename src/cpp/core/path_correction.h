// Iterative path correction (Martínez, Velho & Carvalho 2005, "Computing geodesics on triangular
// meshes"): a path of surface points, consecutive ones sharing a face, is shortened in passes.
// Points on edges move to where the straight line in the unfolding crosses their edge (a whole
// run of edge points at once, through the unfolded strip of faces between two fixed points);
// a path vertex whose smaller side angle is < π is released: the path is re-routed across that
// side's unfolded fan. Every move shortens the path, so it converges to a locally shortest one
// (straight on faces and edges, bending only at saddle or boundary vertices), without changing
// the mesh.
#pragma once
#include <cstdint>
#include <vector>

#include "signpost_triangulation.h"

namespace geodesia {

struct CorrectionOptions {
  double angle_tolerance = 1e-9;  // a vertex stays when both its side angles are ≥ π − this
  std::int64_t max_passes = 0;    // 0: 100 000
};

struct CorrectionResult {
  std::vector<InputPoint> points;  // the corrected path on the input surface
  std::vector<index_t> vertices;   // the mesh vertices it still passes through, in order
  std::int64_t passes = 0;
  double length = 0;
  double max_bend = 0;  // the largest π − (smaller side angle) left at an interior path vertex
};

// `mesh` must be unflipped (its faces are the input's). Throws std::invalid_argument when two
// consecutive points share no face.
CorrectionResult correct_path(const SignpostTriangulation& mesh, const std::vector<InputPoint>& path,
                              const CorrectionOptions& options);

}  // namespace geodesia
