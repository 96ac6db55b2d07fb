// Bindings for the regularised distance's fused ADMM step: convert, release the GIL, call; no logic.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/tuple.h>

#include <optional>
#include <stdexcept>
#include <tuple>

#include "numpy_util.h"
#include "regularized_step.h"

namespace nb = nanobind;

template <int D>
using Array = geodesia::bindings::Array<double, D>;
using Faces = nb::ndarray<const std::int64_t, nb::ndim<2>, nb::c_contig, nb::device::cpu>;
using Mutable = nb::ndarray<double, nb::ndim<1>, nb::c_contig, nb::device::cpu>;
using geodesia::AdmmGradientStep;

void bind_regularized(nb::module_& m) {
  nb::class_<AdmmGradientStep>(m, "AdmmGradientStep",
                               "The per-face half of one regularised-distance ADMM iteration, fused.")
      .def(
          "__init__",
          [](AdmmGradientStep* self, Faces faces, Array<3> gradient, Array<1> face_weight, Array<1> vertex_weight) {
            const std::size_t nf = faces.shape(0);
            if (faces.shape(1) != 3 || gradient.shape(0) != nf || gradient.shape(1) != 3 || gradient.shape(2) != 2 ||
                face_weight.shape(0) != nf)
              throw std::invalid_argument("faces (F,3), gradient (F,3,2) and face_weight (F,) disagree");
            new (self) AdmmGradientStep(faces.data(), static_cast<std::int64_t>(nf), gradient.data(),
                                        face_weight.data(), vertex_weight.data(),
                                        static_cast<std::int64_t>(vertex_weight.shape(0)));
          },
          nb::arg("faces"), nb::arg("gradient"), nb::arg("face_weight"), nb::arg("vertex_weight"))
      .def(
          "__call__",
          [](const AdmmGradientStep& self, Array<1> u, double rho, double relax, Mutable z, Mutable y,
             Mutable div_z, Mutable div_y, std::optional<Array<1>> b, double rhs_scale, std::optional<Mutable> rhs) {
            const std::size_t nf = static_cast<std::size_t>(self.n_faces());
            const std::size_t n = static_cast<std::size_t>(self.n_vertices());
            if (u.shape(0) != n || div_z.shape(0) != n || div_y.shape(0) != n || z.shape(0) != 2 * nf ||
                y.shape(0) != 2 * nf)
              throw std::invalid_argument("u, div_z, div_y (n,) and z, y (2F,) disagree with the mesh");
            if (z.data() == y.data() || div_z.data() == div_y.data() || u.data() == div_z.data() ||
                u.data() == div_y.data())
              throw std::invalid_argument("u, z, y, div_z and div_y must be different arrays");
            if (b.has_value() != rhs.has_value()) throw std::invalid_argument("give b and rhs together");
            if (rhs && (b->shape(0) != n || rhs->shape(0) != n))
              throw std::invalid_argument("b and rhs must have shape (n,)");
            for (const double* other : {u.data(), static_cast<const double*>(z.data()), static_cast<const double*>(y.data()),
                                        static_cast<const double*>(div_z.data()),
                                        static_cast<const double*>(div_y.data()), b ? b->data() : nullptr})
              if (rhs && other == rhs->data()) throw std::invalid_argument("rhs must be an array of its own");
            geodesia::AdmmStepNorms r;
            {
              nb::gil_scoped_release release;
              r = self.step(u.data(), rho, relax, z.data(), y.data(), div_z.data(), div_y.data(),
                            b ? b->data() : nullptr, rhs_scale, rhs ? rhs->data() : nullptr);
            }
            return std::make_tuple(r.primal, r.gradient, r.z, r.div_z_change, r.div_y);
          },
          // No implicit conversion of the arrays written in place (a converted copy would take the update).
          nb::arg("u"), nb::arg("rho"), nb::arg("relax"), nb::arg("z").noconvert(), nb::arg("y").noconvert(),
          nb::arg("div_z").noconvert(), nb::arg("div_y").noconvert(), nb::arg("b") = nb::none(),
          nb::arg("rhs_scale") = 1.0, nb::arg("rhs").noconvert() = nb::none(),
          "One step in place on z, y, div_z, div_y (and, with b, the next right-hand side "
          "rhs_scale·(b − div_y + rho·div_z) into rhs); returns the squared norms (primal, |grad u|, |z|, "
          "div z change, div y).");
}
