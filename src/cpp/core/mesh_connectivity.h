// Combinatorial structure of a triangle soup: edges, incidences, boundary, manifoldness,
// orientation and components. Built once by sorting half-edge keys: O(m log m).
#pragma once
#include <cstdint>
#include <vector>

namespace geodesia {

using index_t = std::int32_t;

struct MeshConnectivity {
  index_t n_vertices = 0;
  index_t n_faces = 0;
  std::vector<index_t> faces;  // 3 * n_faces, as given

  // Undirected edges, each stored once as (a, b) with a < b, sorted lexicographically.
  std::vector<index_t> edges;       // 2 * n_edges
  // face_edges[3f + i] is the edge joining faces[3f + i] and faces[3f + (i + 1) % 3].
  std::vector<index_t> face_edges;  // 3 * n_faces
  // Edge -> incident faces (CSR, faces in increasing order).
  std::vector<index_t> edge_face_offsets, edge_faces;
  // Vertex -> incident faces (CSR, faces in increasing order).
  std::vector<index_t> vertex_face_offsets, vertex_faces;
  // Vertex -> neighbouring vertices (CSR, neighbours increasing) and the joining edge.
  std::vector<index_t> vertex_offsets, vertex_neighbors, vertex_neighbor_edges;

  std::vector<index_t> boundary_edges;         // edges with exactly one face
  std::vector<index_t> nonmanifold_edges;      // edges with three or more faces
  std::vector<index_t> nonmanifold_vertices;   // vertices whose faces form several edge-connected fans
  std::vector<index_t> inconsistent_edges;     // two-face edges traversed in the same direction by both
  std::vector<index_t> unreferenced_vertices;  // vertices no face uses
  std::vector<index_t> duplicate_faces;        // pairs (earlier, later) of faces on the same vertices

  // Boundary loops: connected components of the boundary-edge graph, each a vertex walk (CSR).
  std::vector<index_t> boundary_loop_offsets, boundary_loop_vertices;

  // Connected components (through shared vertices); -1 for unreferenced vertices.
  index_t n_components = 0;
  std::vector<index_t> vertex_component, face_component;

  index_t n_edges() const { return static_cast<index_t>(edges.size() / 2); }
};

// The corner (0, 1, 2) of face f at vertex v, -1 when v is not on f.
inline int corner_of(const MeshConnectivity& m, index_t f, index_t v) {
  for (int i = 0; i < 3; ++i)
    if (m.faces[3 * f + i] == v) return i;
  return -1;
}

// Throws std::invalid_argument when an index is out of [0, n_vertices) or a face repeats a vertex.
MeshConnectivity build_connectivity(const std::int64_t* faces, std::int64_t n_faces,
                                    std::int64_t n_vertices);

}  // namespace geodesia
