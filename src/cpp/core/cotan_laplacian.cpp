#include "cotan_laplacian.h"

#include <algorithm>
#include <cmath>

#include "plane_geometry.h"
#include "require.h"

namespace geodesia {

template <class Index>
CsrMatrix<Index> cotan_laplacian(const std::int64_t* faces, std::int64_t n_faces, const double* lengths,
                                 std::int64_t n_vertices, double weight) {
  GEODESIA_REQUIRE(n_faces >= 0 && n_vertices >= 0, "negative sizes");
  GEODESIA_REQUIRE(std::isfinite(weight), "weight must be finite");
  for (std::int64_t k = 0; k < 3 * n_faces; ++k) {
    GEODESIA_REQUIRE(faces[k] >= 0 && faces[k] < n_vertices, "face " << k / 3 << " has vertex " << faces[k]
                                                                          << " outside [0, " << n_vertices << ")");
    GEODESIA_REQUIRE(std::isfinite(lengths[k]) && lengths[k] >= 0, "face " << k / 3 << " has side length " << lengths[k]);
  }
  const std::int64_t n = n_vertices;
  // Per face, the weight of side i (it faces corner i + 2): ½·weight·cot.
  std::vector<double> side_weight(static_cast<std::size_t>(3 * n_faces), 0.0);
  std::vector<std::int64_t> start(static_cast<std::size_t>(n) + 1, 0);  // row sizes, then offsets
  for (std::int64_t f = 0; f < n_faces; ++f) {
    const double* l = lengths + 3 * f;
    const double area = 0.25 * four_areas(l[0], l[1], l[2]);  // as operators.face_areas
    for (int i = 0; i < 3; ++i) {
      const std::int64_t a = faces[3 * f + i], b = faces[3 * f + (i + 1) % 3];
      if (a == b) continue;
      // The corner facing side i sits between sides i + 1 and i + 2.
      const double l1 = l[(i + 1) % 3], l2 = l[(i + 2) % 3];
      if (area > 0) side_weight[3 * f + i] = 0.5 * weight * (l1 * l1 + l2 * l2 - l[i] * l[i]) / (4 * area);
      ++start[a + 1], ++start[b + 1];
    }
  }
  for (std::int64_t v = 0; v < n; ++v) start[v + 1] += start[v] + 1;  // + 1: the diagonal
  const std::int64_t total = start[n];
  CsrMatrix<Index> out;
  std::vector<Index>& column = out.indices;  // filled row by row, then merged in place
  std::vector<double>& value = out.data;
  column.resize(static_cast<std::size_t>(total));
  value.resize(static_cast<std::size_t>(total));
  std::vector<std::int64_t> cursor(start.begin(), start.end() - 1);
  for (std::int64_t v = 0; v < n; ++v) column[cursor[v]] = static_cast<Index>(v), value[cursor[v]++] = 0.0;
  for (std::int64_t f = 0; f < n_faces; ++f)
    for (int i = 0; i < 3; ++i) {
      const std::int64_t a = faces[3 * f + i], b = faces[3 * f + (i + 1) % 3];
      if (a == b) continue;
      const double w = side_weight[3 * f + i];
      column[cursor[a]] = static_cast<Index>(b), value[cursor[a]++] = -w;
      column[cursor[b]] = static_cast<Index>(a), value[cursor[b]++] = -w;
    }
  // Each row: merge repeated columns (each interior side comes from two faces) through `at`,
  // the position of a column in the row being written; sort the few distinct entries by column
  // (insertion sort); set the diagonal to minus the off-diagonal sum; all in place, the write
  // position trailing the read one. (Sorting before merging moved twice the entries: 3× slower.)
  out.indptr.resize(static_cast<std::size_t>(n) + 1);
  out.indptr[0] = 0;
  std::vector<std::int64_t> at(static_cast<std::size_t>(n), -1);
  std::int64_t write = 0;
  for (std::int64_t v = 0; v < n; ++v) {
    const std::int64_t row = write;
    double off_sum = 0;
    for (std::int64_t k = start[v]; k < start[v + 1]; ++k) {
      const Index c = column[k];
      const double x = value[k];
      off_sum += c != v ? x : 0.0;
      if (at[c] >= row) {
        value[at[c]] += x;
      } else {
        at[c] = write;
        column[write] = c, value[write] = x, ++write;
      }
    }
    for (std::int64_t k = row + 1; k < write; ++k) {
      const Index c = column[k];
      const double x = value[k];
      std::int64_t j = k;
      for (; j > row && column[j - 1] > c; --j) column[j] = column[j - 1], value[j] = value[j - 1];
      column[j] = c, value[j] = x;
    }
    for (std::int64_t k = row; k < write; ++k)
      if (column[k] == v) value[k] = -off_sum;
    out.indptr[v + 1] = static_cast<Index>(write);
  }
  column.resize(static_cast<std::size_t>(write));
  value.resize(static_cast<std::size_t>(write));
  return out;
}

template CsrMatrix<std::int32_t> cotan_laplacian<std::int32_t>(const std::int64_t*, std::int64_t, const double*,
                                                               std::int64_t, double);
template CsrMatrix<std::int64_t> cotan_laplacian<std::int64_t>(const std::int64_t*, std::int64_t, const double*,
                                                               std::int64_t, double);

}  // namespace geodesia
