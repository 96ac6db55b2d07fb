// Triangular solves with a sparse Cholesky factor for many right-hand sides at once.
//
// CHOLMOD (through CVXOPT) factorises fast, but its solve runs one right-hand side at a time:
// each reads the whole factor from memory (macaque: 9.8M entries, 22 ms a solve, 100 solves
// 2.2 s). Here the factor is regrouped into supernodes — runs of columns sharing one row
// pattern below their diagonal block, stored as dense column-major blocks — and every
// right-hand side is carried along each supernode in one pass: the factor is read once per
// batch and each entry does k multiply-adds on contiguous rows of the right-hand sides.
#pragma once
#include <cstdint>
#include <vector>

namespace geodesia {

class SupernodalFactor {
 public:
  // A factor of P A Pᵀ in compressed columns (n + 1 column pointers, row indices ascending with
  // the diagonal first in each column): L Lᵀ, or with `unit_diagonal`, L D Lᵀ with unit L and D
  // stored on its diagonal (CHOLMOD's simplicial LDLᵀ). perm[i]: the row of A that is row i of
  // P A Pᵀ. Throws std::invalid_argument on any inconsistency.
  SupernodalFactor(std::int64_t n, const std::int64_t* colptr, const std::int32_t* rowind, const double* values,
                   const std::int64_t* perm, bool unit_diagonal);

  std::int64_t size() const { return n_; }
  std::int64_t n_supernodes() const { return static_cast<std::int64_t>(start_.size()) - 1; }
  bool unit_diagonal() const { return unit_; }

  // The pieces of A⁻¹ B = Pᵀ L⁻ᵀ D⁻¹ L⁻¹ P B on an n × k row-major array, in place.
  void permute(double* B, std::int64_t k) const;    // B ← P B
  void unpermute(double* B, std::int64_t k) const;  // B ← Pᵀ B
  void forward(double* B, std::int64_t k) const;    // B ← L⁻¹ B
  void scale(double* B, std::int64_t k) const;      // B ← D⁻¹ B (nothing for L Lᵀ)
  void backward(double* B, std::int64_t k) const;   // B ← L⁻ᵀ B
  // The steps in order on the n × k array B: 'p' (P), 'f' (L⁻¹), 'd' (D⁻¹), 'b' (L⁻ᵀ),
  // 'u' (Pᵀ); "pfdbu" is A⁻¹. (Two threads on halves of the columns gained 4 % on the macaque:
  // the sweeps are bound by memory traffic, so there is one.)
  void apply(double* B, std::int64_t k, const char* steps) const;

 private:
  std::int64_t n_;
  bool unit_;
  std::vector<std::int64_t> perm_, inverse_perm_;
  std::vector<std::int64_t> start_;        // supernode s: columns [start_[s], start_[s + 1])
  std::vector<std::int64_t> row_offset_;   // its rows below the block: rows_[row_offset_[s] .. row_offset_[s + 1])
  std::vector<std::int32_t> rows_;
  // Its entries at blocks_[block_offset_[s]...]: the w × w diagonal block column-major (zeros
  // above the diagonal), then the |R| × w rows below it row-major (the order both sweeps read).
  std::vector<std::int64_t> block_offset_;
  std::vector<double> blocks_;
  std::vector<double> diagonal_;  // D (unit_ only)
};

}  // namespace geodesia
