// Bindings for intrinsic triangulations: convert, release the GIL, call; no logic.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/tuple.h>

#include <cmath>
#include <stdexcept>
#include <tuple>

#include "intrinsic_triangulation.h"
#include "numpy_util.h"

namespace nb = nanobind;
using geodesia::bindings::Array;
using geodesia::IntrinsicTriangulation;
using geodesia::bindings::to_numpy;


void bind_intrinsic(nb::module_& m) {
  m.def(
      "intrinsic_delaunay",
      [](const geodesia::MeshConnectivity& mesh, Array<double, 1> edge_lengths, bool tufted, double mollify_delta,
         double tolerance, std::int64_t max_flips) {
        if (!std::isfinite(tolerance) || tolerance < 0) throw std::invalid_argument("tolerance must be >= 0");
        const double* data = edge_lengths.data();
        const auto n = static_cast<std::int64_t>(edge_lengths.shape(0));
        IntrinsicTriangulation t;
        double eps = 0;
        std::int64_t flips = 0;
        {
          nb::gil_scoped_release release;
          t = tufted ? geodesia::tufted_cover(mesh, data, n) : geodesia::intrinsic_from_mesh(mesh, data, n);
          eps = geodesia::mollify(t, mollify_delta);
          flips = geodesia::flip_to_delaunay(t, tolerance, max_flips);
        }
        const std::size_t f = static_cast<std::size_t>(t.n_faces());
        return std::make_tuple(to_numpy(std::move(t.origin), {f, 3}), to_numpy(std::move(t.length), {f, 3}),
                               to_numpy(std::move(t.twin), {f, 3}), flips, eps);
      },
      nb::arg("mesh"), nb::arg("edge_lengths"), nb::arg("tufted"), nb::arg("mollify_delta"),
      nb::arg("tolerance"), nb::arg("max_flips"),
      "Intrinsic Delaunay triangulation (of the mesh or its tufted cover): faces, lengths per slot, "
      "twins, number of flips, mollification epsilon.");
}
