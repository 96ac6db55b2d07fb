// Bindings for the heat method's fused per-face step: convert, release the GIL, call; no logic.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <stdexcept>
#include <vector>

#include "heat_method.h"
#include "numpy_util.h"

namespace nb = nanobind;

template <int D>
using Array = geodesia::bindings::Array<double, D>;  // every array here holds doubles
using Faces = nb::ndarray<const std::int64_t, nb::ndim<2>, nb::c_contig, nb::device::cpu>;

void bind_heat(nb::module_& m) {
  m.def(
      "normalized_gradient_divergence",
      [](Faces faces, Array<3> gradient, Array<1> face_weight, Array<2> u) {
        const std::size_t nf = faces.shape(0);
        if (faces.shape(1) != 3 || gradient.shape(0) != nf || gradient.shape(1) != 3 || gradient.shape(2) != 2 ||
            face_weight.shape(0) != nf)
          throw std::invalid_argument("faces (F,3), gradient (F,3,2) and face_weight (F,) disagree");
        const std::size_t n = u.shape(0), k = u.shape(1);
        if (k == 0) throw std::invalid_argument("u needs at least one column");
        std::vector<double> div(n * k);
        {
          nb::gil_scoped_release release;
          geodesia::normalized_gradient_divergence(faces.data(), static_cast<std::int64_t>(nf), gradient.data(),
                                                   face_weight.data(), u.data(), static_cast<std::int64_t>(n),
                                                   static_cast<std::int64_t>(k), div.data());
        }
        return geodesia::bindings::to_numpy(std::move(div), {n, k});
      },
      nb::arg("faces"), nb::arg("gradient"), nb::arg("face_weight"), nb::arg("u"),
      "Integrated divergence of -grad(u)/|grad(u)| for each column of u.");
}
