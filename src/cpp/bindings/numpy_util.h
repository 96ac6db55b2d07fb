// Conversions between std::vector and numpy arrays for the bindings.
#pragma once
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include <cstddef>
#include <utility>
#include <vector>

namespace geodesia::bindings {

namespace nb = nanobind;

// A read-only, C-contiguous CPU array argument of D dimensions.
template <class T, int D>
using Array = nb::ndarray<const T, nb::ndim<D>, nb::c_contig, nb::device::cpu>;

// A fresh numpy array that owns the vector's buffer (no copy).
template <class T>
nb::ndarray<nb::numpy, T> to_numpy(std::vector<T>&& values, std::initializer_list<std::size_t> shape) {
  auto* owned = new std::vector<T>(std::move(values));
  nb::capsule owner(owned, [](void* p) noexcept { delete static_cast<std::vector<T>*>(p); });
  return nb::ndarray<nb::numpy, T>(owned->data(), shape, owner);
}

template <class T>
nb::ndarray<nb::numpy, T> to_numpy(std::vector<T>&& values) {
  const std::size_t n = values.size();
  return to_numpy(std::move(values), {n});
}

// A read-only numpy view of a vector owned by a bound C++ object (bind with reference_internal).
template <class T>
nb::ndarray<nb::numpy, const T> view(const std::vector<T>& values, std::size_t columns = 1) {
  const std::size_t rows = columns ? values.size() / columns : 0;
  if (columns == 1) return nb::ndarray<nb::numpy, const T>(values.data(), {rows});
  return nb::ndarray<nb::numpy, const T>(values.data(), {rows, columns});
}

}  // namespace geodesia::bindings
