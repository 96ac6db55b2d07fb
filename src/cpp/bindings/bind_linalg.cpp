// Bindings for the supernodal triangular solves: convert, release the GIL, call; no logic.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/string.h>

#include <cstring>
#include <stdexcept>
#include <string>

#include "numpy_util.h"
#include "supernodal_solve.h"

namespace nb = nanobind;
using geodesia::SupernodalFactor;
using geodesia::bindings::Array;
using geodesia::bindings::to_numpy;

void bind_linalg(nb::module_& m) {
  nb::class_<SupernodalFactor>(m, "SupernodalFactor")
      .def(
          "__init__",
          [](SupernodalFactor* self, Array<std::int64_t, 1> colptr, Array<std::int32_t, 1> rowind,
             Array<double, 1> values, Array<std::int64_t, 1> perm, bool unit_diagonal) {
            const std::int64_t n = static_cast<std::int64_t>(perm.shape(0));
            if (static_cast<std::int64_t>(colptr.shape(0)) != n + 1) throw std::invalid_argument("factor: colptr must have n + 1 entries");
            if (rowind.shape(0) != values.shape(0)) throw std::invalid_argument("factor: rowind and values differ in length");
            if (colptr(n) != static_cast<std::int64_t>(values.shape(0))) throw std::invalid_argument("factor: colptr[n] is not the entry count");
            for (std::int64_t j = 0; j < n; ++j)
              if (colptr(j) < 0 || colptr(j + 1) < colptr(j) || colptr(j + 1) > colptr(n))
                throw std::invalid_argument("factor: column pointers are not ascending");
            nb::gil_scoped_release release;
            new (self) SupernodalFactor(n, colptr.data(), rowind.data(), values.data(), perm.data(), unit_diagonal);
          },
          nb::arg("colptr"), nb::arg("rowind"), nb::arg("values"), nb::arg("perm"), nb::arg("unit_diagonal"))
      .def_prop_ro("n", &SupernodalFactor::size)
      .def_prop_ro("n_supernodes", &SupernodalFactor::n_supernodes)
      .def(
          "apply",
          [](const SupernodalFactor& f, Array<double, 2> b, const std::string& steps) {
            if (static_cast<std::int64_t>(b.shape(0)) != f.size()) throw std::invalid_argument("right-hand sides must have n rows");
            for (char c : steps)
              if (std::strchr("pfdbu", c) == nullptr) throw std::invalid_argument("steps are letters of 'pfdbu'");
            std::vector<double> x(b.data(), b.data() + b.size());
            {
              nb::gil_scoped_release release;
              f.apply(x.data(), static_cast<std::int64_t>(b.shape(1)), steps.c_str());
            }
            return to_numpy(std::move(x), {b.shape(0), b.shape(1)});
          },
          nb::arg("b"), nb::arg("steps") = "pfdbu",
          "The steps, in order, on a copy of the (n, k) array b: p (P b), f (L⁻¹), d (D⁻¹), b (L⁻ᵀ), u (Pᵀ).");
}
