// Bindings for back-tracing distance fields into paths: convert, release the GIL, call; no logic.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/tuple.h>

#include <cmath>
#include <stdexcept>
#include <tuple>

#include "backtrace.h"
#include "numpy_util.h"

namespace nb = nanobind;
using geodesia::bindings::Array;
using geodesia::index_t;
using geodesia::TracePoint;
using geodesia::bindings::to_numpy;


void bind_backtrace(nb::module_& m) {
  m.def(
      "backtrace",
      [](const geodesia::MeshConnectivity& mesh, Array<double, 2> vertices, Array<double, 1> field, index_t start_face,
         Array<double, 1> start_bary, Array<std::uint8_t, 1> source_vertex, Array<index_t, 1> source_faces,
         Array<double, 2> source_bary, std::int64_t max_steps) {
        const auto n = static_cast<std::size_t>(mesh.n_vertices);
        if (vertices.shape(0) != n || vertices.shape(1) != 3) throw std::invalid_argument("vertices must be (n, 3)");
        if (field.shape(0) != n) throw std::invalid_argument("field must have one value per vertex");
        if (start_bary.shape(0) != 3) throw std::invalid_argument("start barycentric needs 3 values");
        if (source_vertex.shape(0) != n) throw std::invalid_argument("source_vertex must have one entry per vertex");
        if (source_bary.shape(0) != source_faces.shape(0) || (source_bary.shape(0) && source_bary.shape(1) != 3))
          throw std::invalid_argument("source faces and barycentric rows differ");
        for (std::size_t i = 0; i < n; ++i)
          if (std::isnan(field(i))) throw std::invalid_argument("field holds NaN");
        geodesia::BacktraceOptions options;
        options.source_vertex.assign(source_vertex.data(), source_vertex.data() + n);
        for (std::size_t k = 0; k < source_faces.shape(0); ++k) {
          options.source_faces.push_back(source_faces(k));
          options.source_points.push_back({source_faces(k), {source_bary(k, 0), source_bary(k, 1), source_bary(k, 2)}});
        }
        options.max_steps = max_steps;
        const TracePoint start{start_face, {start_bary(0), start_bary(1), start_bary(2)}};
        geodesia::BacktraceResult r;
        {
          nb::gil_scoped_release release;
          r = geodesia::backtrace(mesh, vertices.data(), field.data(), start, options);
        }
        std::vector<index_t> faces(r.points.size());
        std::vector<double> bary(3 * r.points.size());
        for (std::size_t k = 0; k < r.points.size(); ++k) {
          faces[k] = r.points[k].face;
          for (int i = 0; i < 3; ++i) bary[3 * k + i] = r.points[k].bary[i];
        }
        const std::size_t k = faces.size();
        return std::make_tuple(to_numpy(std::move(faces)), to_numpy(std::move(bary), {k, 3}), r.reached);
      },
      nb::arg("mesh"), nb::arg("vertices"), nb::arg("field"), nb::arg("start_face"), nb::arg("start_bary"),
      nb::arg("source_vertex"), nb::arg("source_faces"), nb::arg("source_bary"), nb::arg("max_steps"));
}
