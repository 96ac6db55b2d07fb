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
#include "numpy_util.h"

namespace nb = nanobind;
using geodesia::index_t;
using geodesia::bindings::to_numpy;

namespace {

// One triangulation per solver; queries are serialised (each flips it, then rolls back).
struct FlipCore {
  std::unique_ptr<geodesia::SignpostTriangulation> tri;
  std::mutex lock;
};

}  // namespace

void bind_flip(nb::module_& m) {
  nb::class_<FlipCore>(m, "FlipCore")
      .def(
          "__init__",
          [](FlipCore* self, const geodesia::MeshConnectivity& mesh,
             nb::ndarray<const double, nb::ndim<1>, nb::c_contig, nb::device::cpu> lengths) {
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
              const std::size_t k = p.polyline.size();
              std::vector<index_t> faces(k);
              std::vector<double> bary(3 * k);
              for (std::size_t i = 0; i < k; ++i) {
                faces[i] = p.polyline[i].face;
                for (int j = 0; j < 3; ++j) bary[3 * i + j] = p.polyline[i].bary[j];
              }
              paths.append(nb::make_tuple(to_numpy(std::move(faces)), to_numpy(std::move(bary), {k, 3}),
                                          to_numpy(std::move(p.vertices)), p.length, p.max_bend, p.traced));
            }
            return nb::make_tuple(paths, r.report.iterations, r.report.hit_iteration_cap);
          },
          nb::arg("sequences"), nb::arg("closed"), nb::arg("marked"), nb::arg("dijkstra"), nb::arg("angle_tolerance"),
          nb::arg("max_iterations"), nb::arg("min_relative_length"), nb::arg("keep_side"),
          "Shorten paths through the vertex sequences; returns ([(faces, bary, vertices, length, max_bend, "
          "traced)], iterations, hit_iteration_cap).");
}
