// Bindings for FlipOut geodesics: convert, release the GIL, call; no logic.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/tuple.h>
#include <nanobind/stl/vector.h>

#include <memory>
#include <mutex>
#include <stdexcept>
#include <tuple>

#include "flip_geodesics.h"
#include "path_correction.h"
#include "numpy_util.h"

namespace nb = nanobind;
using geodesia::bindings::Array;
using geodesia::index_t;
using geodesia::bindings::to_numpy;

namespace {

// One triangulation per solver; queries are serialised (each flips it, then rolls back).
struct FlipCore {
  std::unique_ptr<geodesia::SignpostTriangulation> tri;
  std::mutex lock;
};

// Surface points as (faces (k,), barycentric (k, 3)) arrays.
nb::tuple points_to_numpy(const std::vector<geodesia::InputPoint>& points) {
  const std::size_t k = points.size();
  std::vector<index_t> faces(k);
  std::vector<double> bary(3 * k);
  for (std::size_t i = 0; i < k; ++i) {
    faces[i] = points[i].face;
    for (int j = 0; j < 3; ++j) bary[3 * i + j] = points[i].bary[j];
  }
  return nb::make_tuple(to_numpy(std::move(faces)), to_numpy(std::move(bary), {k, 3}));
}

}  // namespace

void bind_flip(nb::module_& m) {
  nb::class_<FlipCore>(m, "FlipCore")
      .def(
          "__init__",
          [](FlipCore* self, const geodesia::MeshConnectivity& mesh,
             Array<double, 1> lengths) {
            new (self) FlipCore();
            const double* data = lengths.data();
            const auto n = static_cast<std::int64_t>(lengths.shape(0));
            nb::gil_scoped_release release;
            self->tri = std::make_unique<geodesia::SignpostTriangulation>(mesh, data, n);
          },
          nb::arg("mesh"), nb::arg("edge_lengths"))
      .def(
          "run",
          [](FlipCore& self, std::vector<std::vector<index_t>> sequences, std::vector<bool> closed_flags,
             std::vector<index_t> marked, bool dijkstra, double angle_tolerance, std::int64_t max_iterations,
             double min_relative_length, std::vector<int> keep_side_in) {
            std::vector<signed char> keep_side(keep_side_in.begin(), keep_side_in.end());
            std::vector<char> closed(closed_flags.begin(), closed_flags.end());
            geodesia::FlipOptions o;
            o.angle_tolerance = angle_tolerance;
            o.max_iterations = max_iterations;
            o.min_relative_length = min_relative_length;
            geodesia::FlipQueryResult r;
            {
              nb::gil_scoped_release release;
              std::lock_guard<std::mutex> guard(self.lock);
              r = geodesia::flip_geodesics(*self.tri, sequences, closed, marked, dijkstra, o, keep_side);
            }
            nb::list paths;
            for (auto& p : r.paths) {
              const nb::tuple pts = points_to_numpy(p.polyline);
              paths.append(nb::make_tuple(pts[0], pts[1], to_numpy(std::move(p.vertices)), p.length, p.max_bend,
                                          p.traced));
            }
            return nb::make_tuple(paths, r.report.iterations, r.report.hit_iteration_cap);
          },
          nb::arg("sequences"), nb::arg("closed"), nb::arg("marked"), nb::arg("dijkstra"), nb::arg("angle_tolerance"),
          nb::arg("max_iterations"), nb::arg("min_relative_length"), nb::arg("keep_side"),
          "Shorten paths through the vertex sequences; returns ([(faces, bary, vertices, length, max_bend, "
          "traced)], iterations, hit_iteration_cap).")
      .def(
          "bezier",
          [](FlipCore& self, std::vector<index_t> control, int rounds, double angle_tolerance,
             std::int64_t max_iterations) {
            geodesia::FlipOptions o;
            o.angle_tolerance = angle_tolerance;
            o.max_iterations = max_iterations;
            geodesia::FlipPathResult r;
            {
              nb::gil_scoped_release release;
              std::lock_guard<std::mutex> guard(self.lock);
              r = geodesia::flip_bezier(*self.tri, control, rounds, o);
            }
            const nb::tuple pts = points_to_numpy(r.polyline), curve = points_to_numpy(r.curve_points);
            return nb::make_tuple(pts[0], pts[1], curve[0], curve[1], r.length, r.traced);
          },
          nb::arg("control"), nb::arg("rounds"), nb::arg("angle_tolerance"), nb::arg("max_iterations"),
          "Geodesic Bezier curve by de Casteljau subdivision; returns (faces, bary, curve faces, curve bary, "
          "length, traced).")
      .def(
          "correct",
          [](FlipCore& self, Array<index_t, 1> faces,
             Array<double, 2> bary, double angle_tolerance,
             std::int64_t max_passes) {
            const std::size_t k = faces.shape(0);
            if (bary.shape(0) != k || bary.shape(1) != 3) throw std::invalid_argument("faces (k,) and bary (k, 3) disagree");
            std::vector<geodesia::InputPoint> path(k);
            for (std::size_t i = 0; i < k; ++i) path[i] = {faces(i), {bary(i, 0), bary(i, 1), bary(i, 2)}};
            geodesia::CorrectionOptions o;
            o.angle_tolerance = angle_tolerance;
            o.max_passes = max_passes;
            geodesia::CorrectionResult r;
            {
              nb::gil_scoped_release release;
              std::lock_guard<std::mutex> guard(self.lock);  // the triangulation must be unflipped
              r = geodesia::correct_path(*self.tri, path, o);
            }
            const nb::tuple pts = points_to_numpy(r.points);
            return nb::make_tuple(pts[0], pts[1], to_numpy(std::move(r.vertices)), r.length, r.max_bend, r.passes);
          },
          nb::arg("faces"), nb::arg("bary"), nb::arg("angle_tolerance"), nb::arg("max_passes"),
          "Martinez-Velho-Carvalho correction of a surface path; returns (faces, bary, vertices, length, "
          "max_bend, passes).");
}
