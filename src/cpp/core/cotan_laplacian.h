// The cotan Laplacian assembled straight into canonical CSR (sorted columns, no duplicates, every
// diagonal entry stored): one counting pass by row instead of scipy's triplet sort, transpose and
// two sparse sums.
#pragma once
#include <cstdint>
#include <vector>

namespace geodesia {

template <class Index>
struct CsrMatrix {
  std::vector<Index> indptr, indices;
  std::vector<double> data;
};

// faces: (F, 3) vertex indices into [0, n); lengths: (F, 3), side i joining corners i and i + 1.
// L_ij = −½·weight·Σ cot of the corners facing side ij, L_ii = −Σ_j L_ij (rows sum to 0). A side
// whose two ends are one vertex (possible in an intrinsic triangulation) adds nothing; faces of
// zero area (Kahan's Heron formula) add nothing either. Index: std::int32_t or std::int64_t
// (the caller picks int32 when 6F + n fits).
template <class Index>
CsrMatrix<Index> cotan_laplacian(const std::int64_t* faces, std::int64_t n_faces, const double* lengths,
                                 std::int64_t n_vertices, double weight);

}  // namespace geodesia
