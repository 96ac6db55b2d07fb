// An intrinsic triangulation that remembers where it lies on the input surface (Sharp, Soliman &
// Crane 2019, "Navigating Intrinsic Triangulations"): halfedge connectivity changed by intrinsic
// edge flips, edge lengths, and per halfedge a *signpost*, the direction of the edge at its origin
// as an angle in [0, Θ_v) of the origin's angular coordinate. Flips never move vertices or change
// Θ_v, so that coordinate is the input's; an intrinsic edge is found on the input surface by
// walking a straight line from its origin in the signpost's direction for its length.
//
// Halfedges 2e and 2e + 1 are the two sides of edge e; a boundary edge's outer side has face -1.
// (The slot-based IntrinsicTriangulation serves the Laplacian, which needs no correspondence.)
#pragma once
#include <cstdint>
#include <vector>

#include "mesh_connectivity.h"

namespace geodesia {

// A point of the input surface: input face and barycentric coordinates in that face's corner order.
struct InputPoint {
  index_t face;
  double bary[3];
};

class SignpostTriangulation {
 public:
  // Requires a consistently oriented, edge- and vertex-manifold mesh, positive edge lengths (one
  // per mesh edge) and triangles that satisfy the strict triangle inequality. Unreferenced
  // vertices are kept, isolated.
  SignpostTriangulation(const MeshConnectivity& mesh, const double* edge_lengths, std::int64_t n_lengths);

  index_t n_vertices() const { return static_cast<index_t>(total_angle_.size()); }
  index_t n_edges() const { return static_cast<index_t>(length_.size()); }
  static index_t twin(index_t h) { return h ^ 1; }
  static index_t edge(index_t h) { return h >> 1; }
  index_t next(index_t h) const { return next_[h]; }
  index_t prev(index_t h) const { return next_[next_[h]]; }  // interior halfedges only
  index_t origin(index_t h) const { return origin_[h]; }
  index_t dest(index_t h) const { return origin_[h ^ 1]; }
  index_t face(index_t h) const { return face_[h]; }
  double length(index_t e) const { return length_[e]; }
  double signpost(index_t h) const { return signpost_[h]; }
  double total_angle(index_t v) const { return total_angle_[v]; }
  bool on_boundary(index_t v) const { return on_boundary_[v]; }
  bool is_input_edge(index_t e) const { return input_edge_[e]; }
  // An outgoing halfedge with a face (the angle-0 one on the boundary); -1 for unreferenced vertices.
  index_t vertex_halfedge(index_t v) const { return vertex_halfedge_[v]; }
  // The next outgoing halfedge counter-clockwise about origin(h); -1 after the boundary one.
  index_t ccw(index_t h) const { return face_[h] < 0 ? -1 : twin(prev(h)); }
  index_t n_faces() const { return static_cast<index_t>(face_halfedge_.size()); }
  index_t face_halfedge(index_t f) const { return face_halfedge_[f]; }
  // The slot (0, 1, 2) of origin(h) in the input face's corner order (input halfedges only).
  int input_slot(index_t h) const { return in_slot_[h]; }
  // The interior angle of face(h) at origin(h).
  double corner_angle(index_t h) const;
  // The halfedge from a to b, -1 when none (meaningful while no flip has made parallel edges).
  index_t find_halfedge(index_t a, index_t b) const;

  // Flips interior edge e inside its quad. False (and nothing changes) when e is a boundary edge,
  // its two faces coincide, an endpoint would keep a single edge, or the quad is not strictly
  // convex (either new triangle would have less than `tolerance` times the quad's area).
  bool flip(index_t e, double tolerance = 1e-8);

  // Splits edge e at t ∈ (0, 1) (from origin(2e)): a new vertex m (returned) with angle sum 2π
  // (π on the boundary), joined to the opposite corners; halfedge 2e then runs origin -> m and
  // the new edge's even halfedge m -> the old destination. m's place on the input surface is
  // found by tracing the edge for t·ℓ; its angle 0 points along m -> old destination.
  index_t split_edge(index_t e, double t);
  bool is_input_vertex(index_t v) const { return v < n_input_vertices_; }

  // Undo: every flip or split after checkpoint() can be rolled back, restoring the state exactly
  // (flips by an undo log; the first split takes a full snapshot).
  void checkpoint();
  void rollback();

  // The intrinsic edge h on the input surface: origin, every input-edge crossing, destination.
  // `reached` is false when the straight walk did not arrive next to the destination.
  std::vector<InputPoint> trace_to_input(index_t h, bool* reached) const;
  // A vertex as an input point (in some incident face; an inserted vertex's location).
  InputPoint input_vertex(index_t v) const;

 private:
  struct Undo {
    index_t e, i, j, vh_i, vh_j;
    index_t next[6], face[6], origin[2];
    double signpost[2], length;
    bool input_edge;
  };
  struct Walk {
    std::vector<InputPoint> crossings;
    std::vector<index_t> crossed;  // the input halfedge of each crossing, in the face walked out of
    index_t last_face = -1;        // the input face the walk ended in
    InputPoint end{};
    double end_angle = 0;          // the walk's direction at the end, in last_face's standard layout
    bool left_surface = false;
  };
  struct Snapshot {
    std::vector<index_t> next, origin, face, vertex_halfedge, face_halfedge;
    std::vector<double> length, signpost, total_angle, angle_offset;
    std::vector<char> on_boundary, input_edge;
    std::vector<InputPoint> location;
    std::size_t undo_size = 0;
    bool taken = false;
  };
  double wrap(index_t v, double angle) const;
  // A straight walk on the input from vertex v's direction `angle` (or from an inserted vertex's
  // location), for `distance`.
  Walk walk_input(index_t v, double angle, double distance) const;
  void take_snapshot();

  std::vector<index_t> next_, origin_, face_, vertex_halfedge_, face_halfedge_;
  std::vector<double> length_, signpost_, total_angle_;
  std::vector<char> on_boundary_, input_edge_;
  std::vector<Undo> undo_;
  Snapshot snapshot_;
  bool logging_ = false;
  index_t n_input_vertices_ = 0;
  // Inserted vertices: where they are on the input, and the standard-layout angle of their angle 0.
  std::vector<InputPoint> location_;
  std::vector<double> angle_offset_;
  // The input mesh, frozen: connectivity, lengths, the slot of each halfedge's origin in its face.
  std::vector<index_t> in_next_, in_origin_, in_face_, in_ref_, in_face_halfedge_;
  std::vector<signed char> in_slot_;
  std::vector<double> in_length_;
};

// Angle between sides a and b of a triangle whose third side is c (stable half-angle formula).
double triangle_angle(double a, double b, double c);

}  // namespace geodesia
