// Bindings for the discrete operators assembled in C++: convert, release the GIL, call; no logic.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <cstdint>
#include <limits>
#include <stdexcept>

#include "cotan_laplacian.h"
#include "numpy_util.h"

namespace nb = nanobind;
using geodesia::bindings::Array;

namespace {

template <class Index>
nb::tuple laplacian_arrays(const Array<std::int64_t, 2>& faces, const Array<double, 2>& lengths, std::int64_t n,
                           double weight) {
  geodesia::CsrMatrix<Index> L;
  {
    nb::gil_scoped_release release;
    L = geodesia::cotan_laplacian<Index>(faces.data(), static_cast<std::int64_t>(faces.shape(0)), lengths.data(), n,
                                         weight);
  }
  return nb::make_tuple(geodesia::bindings::to_numpy(std::move(L.indptr)),
                        geodesia::bindings::to_numpy(std::move(L.indices)),
                        geodesia::bindings::to_numpy(std::move(L.data)));
}

}  // namespace

void bind_operators(nb::module_& m) {
  m.def(
      "cotan_laplacian_csr",
      [](Array<std::int64_t, 2> faces, Array<double, 2> lengths, std::int64_t n_vertices, double weight) {
        if (faces.shape(1) != 3 || lengths.shape(0) != faces.shape(0) || lengths.shape(1) != 3)
          throw std::invalid_argument("faces and lengths must both have shape (F, 3)");
        if (n_vertices < 0) throw std::invalid_argument("n_vertices must be >= 0");
        // Entries at most 6F + n: int32 indices (scipy's own choice) whenever they fit.
        const double most = 6.0 * static_cast<double>(faces.shape(0)) + static_cast<double>(n_vertices);
        if (most < static_cast<double>(std::numeric_limits<std::int32_t>::max()))
          return laplacian_arrays<std::int32_t>(faces, lengths, n_vertices, weight);
        return laplacian_arrays<std::int64_t>(faces, lengths, n_vertices, weight);
      },
      nb::arg("faces"), nb::arg("lengths"), nb::arg("n_vertices"), nb::arg("weight") = 1.0,
      "(indptr, indices, data) of the cotan Laplacian in canonical CSR, every diagonal entry stored.");
}
