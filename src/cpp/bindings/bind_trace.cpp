// Bindings for straightest geodesics: convert, release the GIL, call; no logic.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/tuple.h>

#include <stdexcept>
#include <string>
#include <tuple>

#include "numpy_util.h"
#include "trace_geodesic.h"

namespace nb = nanobind;
using geodesia::bindings::Array;
using geodesia::bindings::to_numpy;


namespace {

void check_vertices(const geodesia::MeshConnectivity& mesh, const Array<double, 2>& vertices) {
  if (vertices.shape(0) != static_cast<std::size_t>(mesh.n_vertices) || vertices.shape(1) != 3)
    throw std::invalid_argument("vertices must be (n, 3)");
}

// Trace (GIL released) and return (faces, bary, length, hit_boundary, end_direction, positions).
nb::tuple run_trace(const geodesia::MeshConnectivity& mesh, const Array<double, 2>& vertices,
                    const geodesia::TraceStep& start, const double dir[3], double length, std::int64_t max_steps) {
  geodesia::TraceOptions o;
  o.length = length;
  o.max_steps = max_steps;
  geodesia::TraceOutput r;
  {
    nb::gil_scoped_release release;
    r = geodesia::trace_geodesic(mesh, vertices.data(), start, dir, o);
  }
  const std::size_t k = r.points.size();
  std::vector<std::int64_t> faces(k);  // int64: what SurfacePoints stores, so no copy in Python
  std::vector<double> b(3 * k);
  for (std::size_t i = 0; i < k; ++i) {
    faces[i] = r.points[i].face;
    for (int j = 0; j < 3; ++j) b[3 * i + j] = r.points[i].bary[j];
  }
  std::vector<double> end_dir(r.end_direction, r.end_direction + 3);
  std::vector<double> positions(3 * k, 0.0);  // saves the caller a numpy pass per call
  for (std::size_t i = 0; i < k; ++i)
    for (int c = 0; c < 3; ++c) {
      const double* v = vertices.data() + 3 * std::size_t(mesh.faces[3 * std::size_t(faces[i]) + c]);
      for (int j = 0; j < 3; ++j) positions[3 * i + j] += b[3 * i + c] * v[j];
    }
  return nb::make_tuple(to_numpy(std::move(faces)), to_numpy(std::move(b), {k, 3}), r.length, r.hit_boundary,
                        to_numpy(std::move(end_dir)), to_numpy(std::move(positions), {k, 3}));
}

}  // namespace

void bind_trace(nb::module_& m) {
  m.def(
      "trace_geodesic",
      [](const geodesia::MeshConnectivity& mesh, Array<double, 2> vertices, geodesia::index_t face,
         Array<double, 1> bary, Array<double, 1> direction, double length, std::int64_t max_steps) {
        check_vertices(mesh, vertices);
        if (bary.shape(0) != 3 || direction.shape(0) != 3) throw std::invalid_argument("bary and direction need 3 values");
        const geodesia::TraceStep start{face, {bary(0), bary(1), bary(2)}};
        const double dir[3] = {direction(0), direction(1), direction(2)};
        return run_trace(mesh, vertices, start, dir, length, max_steps);
      },
      nb::arg("mesh"), nb::arg("vertices"), nb::arg("face"), nb::arg("bary"), nb::arg("direction"), nb::arg("length"),
      nb::arg("max_steps"));
  m.def(
      "trace_geodesic_from_vertex",
      [](const geodesia::MeshConnectivity& mesh, Array<double, 2> vertices, geodesia::index_t vertex,
         Array<double, 1> direction, double length) {
        check_vertices(mesh, vertices);
        if (direction.shape(0) != 3) throw std::invalid_argument("direction needs 3 values");
        const double dir[3] = {direction(0), direction(1), direction(2)};
        const geodesia::index_t face = geodesia::vertex_start_face(mesh, vertices.data(), vertex, dir);
        if (face < 0) throw std::invalid_argument("vertex " + std::to_string(vertex) + " is unreferenced");
        geodesia::TraceStep start{face, {0, 0, 0}};
        start.bary[geodesia::corner_of(mesh, face, vertex)] = 1;
        return run_trace(mesh, vertices, start, dir, length, 0);
      },
      nb::arg("mesh"), nb::arg("vertices"), nb::arg("vertex"), nb::arg("direction"), nb::arg("length"),
      "A trace from a vertex, leaving through the corner whose wedge holds the direction.");
  m.def(
      "trace_geodesics",
      [](const geodesia::MeshConnectivity& mesh, Array<double, 2> vertices, Array<geodesia::index_t, 1> faces,
         Array<double, 2> bary, Array<double, 2> directions, Array<double, 1> lengths) {
        const std::size_t k = faces.shape(0);
        if (vertices.shape(0) != static_cast<std::size_t>(mesh.n_vertices) || vertices.shape(1) != 3)
          throw std::invalid_argument("vertices must be (n, 3)");
        if (bary.shape(0) != k || bary.shape(1) != 3 || directions.shape(0) != k || directions.shape(1) != 3 ||
            lengths.shape(0) != k)
          throw std::invalid_argument("faces (k,), bary (k, 3), directions (k, 3) and lengths (k,) disagree");
        std::vector<geodesia::index_t> end_face(k);
        std::vector<double> end_bary(3 * k), end_dir(3 * k), travelled(k);
        std::vector<std::uint8_t> boundary(k);
        {
          nb::gil_scoped_release release;
          for (std::size_t i = 0; i < k; ++i) {
            geodesia::TraceOptions o;
            o.length = lengths(i);
            const geodesia::TraceStep start{faces(i), {bary(i, 0), bary(i, 1), bary(i, 2)}};
            const double dir[3] = {directions(i, 0), directions(i, 1), directions(i, 2)};
            const geodesia::TraceOutput r = geodesia::trace_geodesic(mesh, vertices.data(), start, dir, o);
            end_face[i] = r.points.back().face;
            for (int j = 0; j < 3; ++j) {
              end_bary[3 * i + j] = r.points.back().bary[j];
              end_dir[3 * i + j] = r.end_direction[j];
            }
            travelled[i] = r.length;
            boundary[i] = r.hit_boundary;
          }
        }
        return std::make_tuple(to_numpy(std::move(end_face)), to_numpy(std::move(end_bary), {k, 3}),
                               to_numpy(std::move(end_dir), {k, 3}), to_numpy(std::move(travelled)),
                               to_numpy(std::move(boundary)));
      },
      nb::arg("mesh"), nb::arg("vertices"), nb::arg("faces"), nb::arg("bary"), nb::arg("directions"), nb::arg("lengths"),
      "End points of many straightest geodesics (one C++ loop, GIL released).");
}
