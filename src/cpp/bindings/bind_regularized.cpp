// Bindings for the regularised distance's fused ADMM step: convert, release the GIL, call; no logic.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/tuple.h>

#include <stdexcept>
#include <tuple>
#include <vector>

#include "numpy_util.h"
#include "regularized_step.h"

namespace nb = nanobind;

template <int D>
using Array = geodesia::bindings::Array<double, D>;
using Faces = nb::ndarray<const std::int64_t, nb::ndim<2>, nb::c_contig, nb::device::cpu>;
using Mutable = nb::ndarray<double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;

void bind_regularized(nb::module_& m) {
  m.def(
      "admm_gradient_step",
      [](Faces faces, Array<3> gradient, Array<1> face_weight, Array<1> u, double rho, double relax, Mutable z,
         Mutable y) {
        const std::size_t nf = faces.shape(0), n = u.shape(0);
        if (faces.shape(1) != 3 || gradient.shape(0) != nf || gradient.shape(1) != 3 || gradient.shape(2) != 2 ||
            face_weight.shape(0) != nf || z.shape(0) != 2 * nf || y.shape(0) != 2 * nf)
          throw std::invalid_argument("faces (F,3), gradient (F,3,2), face_weight (F,), z and y (2F,) disagree");
        if (z.data() == y.data()) throw std::invalid_argument("z and y must be different arrays");
        std::vector<double> div_z(n), div_y(n);
        geodesia::AdmmStepNorms norms;
        {
          nb::gil_scoped_release release;
          norms = geodesia::admm_gradient_step(faces.data(), static_cast<std::int64_t>(nf), gradient.data(),
                                               face_weight.data(), u.data(), static_cast<std::int64_t>(n), rho,
                                               relax, z.data(), y.data(), div_z.data(), div_y.data());
        }
        return std::make_tuple(geodesia::bindings::to_numpy(std::move(div_z)),
                               geodesia::bindings::to_numpy(std::move(div_y)), norms.primal, norms.gradient,
                               norms.z);
      },
      nb::arg("faces"), nb::arg("gradient"), nb::arg("face_weight"), nb::arg("u"), nb::arg("rho"),
      nb::arg("relax"), nb::arg("z"), nb::arg("y"),
      "One fused ADMM z/y step in place; returns (div z, div y, |grad u - z|^2, |grad u|^2, |z|^2), area-weighted.");
}
