// Bindings for exact geodesics: convert, release the GIL, call; no logic.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/tuple.h>

#include <cmath>
#include <stdexcept>
#include <tuple>

#include "exact_geodesics.h"
#include "exact_path.h"
#include "numpy_util.h"

namespace nb = nanobind;
using geodesia::bindings::Array;
using geodesia::index_t;
using geodesia::TraceStep;
using geodesia::bindings::to_numpy;


void bind_exact(nb::module_& m) {
  nb::class_<geodesia::ExactGeodesicMesh>(m, "ExactGeodesicMesh")
      .def("__init__",
           [](geodesia::ExactGeodesicMesh* self, const geodesia::MeshConnectivity& mesh, Array<double, 1> lengths,
              Array<index_t, 1> vertex_order, Array<index_t, 1> face_order) {
             const double* data = lengths.data();
             const auto n = static_cast<std::int64_t>(lengths.shape(0));
             const bool renumber = vertex_order.shape(0) != 0 || face_order.shape(0) != 0;
             if (renumber && (vertex_order.shape(0) != static_cast<std::size_t>(mesh.n_vertices) ||
                              face_order.shape(0) != static_cast<std::size_t>(mesh.n_faces)))
               throw std::invalid_argument("vertex_order and face_order must have one entry per vertex and face");
             nb::gil_scoped_release release;
             new (self) geodesia::ExactGeodesicMesh(mesh, data, n, renumber ? vertex_order.data() : nullptr,
                                                    renumber ? face_order.data() : nullptr);
           },
           nb::arg("mesh"), nb::arg("edge_lengths"), nb::arg("vertex_order"), nb::arg("face_order"),
           nb::keep_alive<1, 2>())
      .def_prop_ro("n_degenerate", [](const geodesia::ExactGeodesicMesh& em) { return em.n_degenerate; })
      .def("run",
           [](const geodesia::ExactGeodesicMesh& em, Array<index_t, 1> faces, Array<double, 2> bary,
              Array<index_t, 1> labels, double max_distance, Array<index_t, 1> targets, std::int64_t max_windows,
              Array<double, 2> positions, Array<double, 1> target_upper, double epsilon, int threads) {
             const std::size_t k = faces.shape(0);
             if (bary.shape(0) != k || (k && bary.shape(1) != 3) || labels.shape(0) != k)
               throw std::invalid_argument("source faces (k,), barycentric (k, 3) and labels (k,) disagree");
             if (std::isnan(max_distance)) throw std::invalid_argument("max_distance is NaN");
             std::vector<geodesia::ExactSource> sources(k);
             for (std::size_t i = 0; i < k; ++i)
               sources[i] = {faces(i), {bary(i, 0), bary(i, 1), bary(i, 2)}, labels(i)};
             geodesia::ExactOptions options;
             options.max_distance = max_distance;
             options.targets.assign(targets.data(), targets.data() + targets.shape(0));
             options.max_windows = max_windows;
             if (!(epsilon >= 0 && epsilon < 1)) throw std::invalid_argument("epsilon must be in [0, 1)");
             options.epsilon = epsilon;
             options.threads = threads;
             if (positions.shape(0) != 0) {  // empty: no point-to-point pruning
               if (positions.shape(0) != static_cast<std::size_t>(em.mesh.n_vertices) || positions.shape(1) != 3)
                 throw std::invalid_argument("positions must be (n_vertices, 3)");
               options.positions = positions.data();
             }
             if (target_upper.shape(0) != 0 && target_upper.shape(0) != targets.shape(0))
               throw std::invalid_argument("target_upper must have one entry per target");
             options.target_upper.assign(target_upper.data(), target_upper.data() + target_upper.shape(0));
             geodesia::ExactResult r;
             {
               nb::gil_scoped_release release;
               r = geodesia::exact_geodesics(em, sources, options);
             }
             return std::make_tuple(to_numpy(std::move(r.distance)), to_numpy(std::move(r.label)), r.windows,
                                    r.max_queue, to_numpy(std::move(r.in_face)), to_numpy(std::move(r.in_angle)),
                                    to_numpy(std::move(r.in_sigma)), to_numpy(std::move(r.in_origin)), r.merges, r.threads);
           },
           nb::arg("faces"), nb::arg("bary"), nb::arg("labels"), nb::arg("max_distance"), nb::arg("targets"),
           nb::arg("max_windows"), nb::arg("positions"), nb::arg("target_upper"), nb::arg("epsilon") = 0.0,
           nb::arg("threads") = 1)
      .def("path",
           [](const geodesia::ExactGeodesicMesh& em, Array<double, 2> vertices, Array<double, 1> distance,
              Array<index_t, 1> in_face, Array<double, 1> in_angle, Array<double, 1> in_sigma,
              Array<index_t, 1> in_origin, index_t target) {
             const std::size_t n = static_cast<std::size_t>(em.mesh.n_vertices);
             if (vertices.shape(0) != n || vertices.shape(1) != 3 || distance.shape(0) != n || in_face.shape(0) != n ||
                 in_angle.shape(0) != n || in_sigma.shape(0) != n || in_origin.shape(0) != n)
               throw std::invalid_argument("arrival arrays must have one entry per vertex");
             for (std::size_t i = 0; i < n; ++i)
               if (in_face(i) < -1 || in_face(i) >= em.mesh.n_faces || in_origin(i) < -1 || in_origin(i) >= em.mesh.n_vertices)
                 throw std::invalid_argument("arrival arrays are corrupt");
             std::vector<geodesia::TraceStep> steps;
             {
               nb::gil_scoped_release release;
               steps = geodesia::exact_path(em, vertices.data(), distance.data(), in_face.data(), in_angle.data(),
                                            in_sigma.data(), in_origin.data(), target);
             }
             std::vector<index_t> faces(steps.size());
             std::vector<double> bary(3 * steps.size());
             for (std::size_t i = 0; i < steps.size(); ++i) {
               faces[i] = steps[i].face;
               for (int j = 0; j < 3; ++j) bary[3 * i + j] = steps[i].bary[j];
             }
             const std::size_t k = faces.size();
             return std::make_tuple(to_numpy(std::move(faces)), to_numpy(std::move(bary), {k, 3}));
           },
           nb::arg("vertices"), nb::arg("distance"), nb::arg("in_face"), nb::arg("in_angle"), nb::arg("in_sigma"),
           nb::arg("in_origin"), nb::arg("target"));
}
