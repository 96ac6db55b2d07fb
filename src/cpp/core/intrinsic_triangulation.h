// Intrinsic triangulations: connectivity plus edge lengths, changed by intrinsic edge flips.
//
// A Δ-complex of halfedge slots, three per face (slot 3f + i runs from corner i to corner i + 1);
// after flips, self-edges and parallel edges are legal, so edges are never looked up by their
// vertex pair. Built either directly from an oriented manifold mesh or as the tufted cover of
// any mesh (Sharp & Crane 2020, "A Laplacian for Nonmanifold Triangle Meshes").
#pragma once
#include <cstdint>
#include <vector>

#include "mesh_connectivity.h"

namespace geodesia {

struct IntrinsicTriangulation {
  index_t n_vertices = 0;
  std::vector<index_t> origin;  // per slot: the vertex the halfedge leaves
  std::vector<index_t> twin;    // per slot: the opposite halfedge, -1 on the boundary
  std::vector<double> length;   // per slot: edge length (equal on twins)
  bool tufted = false;          // a tufted cover counts every input face twice

  index_t n_faces() const { return static_cast<index_t>(origin.size() / 3); }
};

// The mesh itself; requires an edge-manifold, consistently oriented mesh (throws otherwise).
IntrinsicTriangulation intrinsic_from_mesh(const MeshConnectivity& mesh, const double* edge_lengths,
                                           std::int64_t n_lengths);

// The tufted cover: each face twice (as given and reversed), glued around every edge so that each
// cover edge has two sides. Works on any triangle soup with positive edge lengths.
IntrinsicTriangulation tufted_cover(const MeshConnectivity& mesh, const double* edge_lengths,
                                    std::int64_t n_lengths);

// Adds the smallest uniform ε to every length so that each triangle satisfies
// ℓ_i + ℓ_j ≥ ℓ_k + δ (intrinsic mollification). Returns ε (0 when nothing was needed).
double mollify(IntrinsicTriangulation& tri, double delta);

// Flips non-Delaunay interior edges (cot α + cot β < −tolerance) until none is left or
// max_flips is reached. Returns the number of flips.
std::int64_t flip_to_delaunay(IntrinsicTriangulation& tri, double tolerance, std::int64_t max_flips);

}  // namespace geodesia
