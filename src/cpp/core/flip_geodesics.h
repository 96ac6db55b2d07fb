// FlipOut geodesics (Sharp & Crane 2020, "You Can Find Geodesic Paths in Triangle Meshes by Just
// Flipping Edges"): edge paths on an intrinsic triangulation are shortened by flipping the edges
// inside their sharpest wedge (< π) until every joint has both angles ≥ π. The result is an exact
// polyhedral geodesic, locally shortest in the start path's isotopy class; networks of paths share
// pinned (marked) junctions and never cross.
#pragma once
#include <cstdint>
#include <queue>
#include <unordered_map>
#include <vector>

#include "signpost_triangulation.h"

namespace geodesia {

struct FlipOptions {
  double angle_tolerance = 1e-5;      // a joint is straight when both its angles are ≥ π − this
  std::int64_t max_iterations = 0;    // 0: 10^6 wedge straightenings
  double min_relative_length = 0;     // loops stop shrinking below this times their initial length
  double flip_tolerance = 1e-8;       // a flip needs both new triangles above this times the quad's area
};

struct FlipReport {
  std::int64_t iterations = 0;  // wedges straightened or cancelled
  bool hit_iteration_cap = false;
};

class FlipNetwork {
 public:
  explicit FlipNetwork(SignpostTriangulation& tri);

  // A path of consecutive halfedges (each starts where the previous one ends); an open path's
  // endpoints become marked. Returns the path's index.
  int add_path(const std::vector<index_t>& halfedges, bool closed);
  void mark(index_t v);  // a pinned vertex: paths through it keep their joint there
  // side > 0: keep v on the curves' left (a joint there only slides right); side < 0: on the right.
  void keep_side(index_t v, int side);
  FlipReport shorten(const FlipOptions& options);

  // De Casteljau subdivision (Sharp & Crane 2020, after Morera, Velho & Carvalho 2008) of path 0,
  // whose marked vertices are the control points, `rounds` times; path 0 then approximates the
  // geodesic Bézier curve. Returns the on-curve vertices (parameters k / 2^rounds, in order).
  std::vector<index_t> bezier(int rounds, const FlipOptions& options);

  int n_paths() const { return static_cast<int>(head_.size()); }
  std::vector<index_t> halfedges(int p) const;
  double length(int p) const { return length_[p]; }
  bool closed(int p) const { return closed_[p]; }
  // The largest π − (smaller angle) over the unmarked joints of path p; 0 when all are straight.
  double max_bend(int p) const;

 private:
  struct Joint {
    double beta;
    index_t s1, s2;
    int side;  // 0: left of the path, 1: right, 2: out-and-back to cancel
    bool operator>(const Joint& o) const { return beta > o.beta; }
  };
  void sides(index_t s1, index_t s2, double* left, double* right) const;
  void push_joint(index_t s1);
  std::vector<index_t> fan(index_t start, index_t end) const;
  bool outermost(index_t s, index_t side_halfedge) const;
  bool flip_out(const Joint& j, const FlipOptions& o);
  void cancel(index_t s1, index_t s2);
  index_t new_segment(index_t he, int path, index_t wedge_side);
  void kill(index_t s);
  void link(index_t a, index_t b);
  std::vector<index_t> ordered(int p) const;  // the path's segments in order
  index_t midpoint(index_t from, index_t to);  // split the path between two of its vertices in half
  void subdivide(index_t first, index_t last, int rounds, const FlipOptions& options,
                 std::vector<index_t>& on_curve);

  SignpostTriangulation& tri_;
  // Segments: a halfedge each, doubly linked into their path.
  std::vector<index_t> he_, prev_, next_;
  std::vector<int> path_of_;
  std::vector<char> alive_;
  // Per path.
  std::vector<index_t> head_;
  std::vector<char> closed_, frozen_;
  std::vector<double> length_, initial_length_;
  std::vector<char> marked_;
  std::vector<signed char> keep_side_;
  // Segments on each edge, ordered from the side of face(2e) to the side of face(2e + 1).
  std::unordered_map<index_t, std::vector<index_t>> on_edge_;
  std::priority_queue<Joint, std::vector<Joint>, std::greater<Joint>> queue_;
  double tolerance_ = 1e-5;
};

// One query: paths through the given vertex sequences (consecutive vertices joined by a shortest
// edge path, or without `dijkstra` by their shared edge where they have one), marked vertices pinned, shortened, traced onto the
// input; `keep_side` (empty or one per vertex) constrains the sides as in FlipNetwork::keep_side; the
// triangulation is rolled back afterwards, so one SignpostTriangulation serves many.
struct FlipPathResult {
  std::vector<InputPoint> polyline;  // on the input surface, vertices included
  std::vector<index_t> vertices;     // the intrinsic path's vertices in order
  double length = 0;                 // intrinsic length (the polyline's, to round-off)
  double max_bend = 0;
  bool traced = true;                // every intrinsic edge arrived next to its end on the input
  std::vector<InputPoint> curve_points;  // Bézier only: the on-curve points
};
struct FlipQueryResult {
  std::vector<FlipPathResult> paths;
  FlipReport report;
};
FlipQueryResult flip_geodesics(SignpostTriangulation& tri, const std::vector<std::vector<index_t>>& sequences,
                               const std::vector<char>& closed, const std::vector<index_t>& marked, bool dijkstra,
                               const FlipOptions& options, const std::vector<signed char>& keep_side = {});

// A geodesic Bézier curve with the control vertices, subdivided `rounds` times (each round doubles
// the on-curve points); rolled back like flip_geodesics. FlipPathResult::vertices holds the
// on-curve vertices (start, interior k / 2^rounds, end).
FlipPathResult flip_bezier(SignpostTriangulation& tri, const std::vector<index_t>& control, int rounds,
                           const FlipOptions& options);

// The shortest edge path from a to b (Dijkstra over the current edges); empty when unreachable.
std::vector<index_t> shortest_edge_path(const SignpostTriangulation& tri, index_t a, index_t b);

}  // namespace geodesia
