#include "supernodal_solve.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include "require.h"

// The sweeps are k-wide multiply-adds on contiguous rows: built twice on x86-64 with GCC, the
// AVX2/FMA copy chosen at load time where the processor has it (the portable build is SSE2).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__)
#define GEODESIA_WIDE_SIMD __attribute__((target_clones("default", "arch=x86-64-v3")))
#else
#define GEODESIA_WIDE_SIMD
#endif

namespace geodesia {
namespace {

constexpr std::int64_t kMaxWidth = 128;  // longer runs split: bounds the zeros above a block's diagonal

// y -= l · x over k entries.
inline void subtract_scaled(double* y, double l, const double* x, std::int64_t k) {
  for (std::int64_t t = 0; t < k; ++t) y[t] -= l * x[t];
}

// y -= Σ_j l[j] · X[j] over k entries (rows X[j] k apart), C entries of y at a time in
// registers: one load and store of y for all w rows instead of one per row.
template <std::int64_t C>
inline void subtract_combination(double* y, const double* l, const double* X, std::int64_t w, std::int64_t k) {
  std::int64_t t0 = 0;
  for (; t0 + C <= k; t0 += C) {
    double acc[C];
    for (std::int64_t t = 0; t < C; ++t) acc[t] = y[t0 + t];
    for (std::int64_t j = 0; j < w; ++j) {
      const double lj = l[j];
      const double* x = X + j * k + t0;
      for (std::int64_t t = 0; t < C; ++t) acc[t] -= lj * x[t];
    }
    for (std::int64_t t = 0; t < C; ++t) y[t0 + t] = acc[t];
  }
  for (std::int64_t j = 0; j < w; ++j) subtract_scaled(y + t0, l[j], X + j * k + t0, k - t0);
}

}  // namespace

SupernodalFactor::SupernodalFactor(std::int64_t n, const std::int64_t* colptr, const std::int32_t* rowind,
                                   const double* values, const std::int64_t* perm, bool unit_diagonal)
    : n_(n), unit_(unit_diagonal), perm_(perm, perm + n), inverse_perm_(static_cast<std::size_t>(n)) {
  GEODESIA_REQUIRE(n >= 0 && colptr[0] == 0, "factor: bad column pointers");
  std::vector<char> seen(static_cast<std::size_t>(n), 0);
  for (std::int64_t i = 0; i < n; ++i) {
    GEODESIA_REQUIRE(perm[i] >= 0 && perm[i] < n && !seen[perm[i]], "factor: the permutation is not one");
    seen[perm[i]] = 1;
    inverse_perm_[perm[i]] = i;
  }
  for (std::int64_t j = 0; j < n; ++j) {
    GEODESIA_REQUIRE(colptr[j + 1] > colptr[j], "factor: column " << j << " is empty");
    GEODESIA_REQUIRE(rowind[colptr[j]] == j, "factor: column " << j << " does not start on its diagonal");
    const double d = values[colptr[j]];
    GEODESIA_REQUIRE(std::isfinite(d) && (unit_diagonal ? d != 0 : d > 0), "factor: bad diagonal at " << j);
    for (std::int64_t p = colptr[j] + 1; p < colptr[j + 1]; ++p)
      GEODESIA_REQUIRE(rowind[p] > rowind[p - 1] && rowind[p] < n, "factor: rows of column " << j << " are not ascending");
  }
  // Supernodes: column j + 1 joins j's run when its rows are j's without the diagonal.
  start_.push_back(0);
  for (std::int64_t j = 0; j + 1 < n; ++j) {
    const std::int64_t count = colptr[j + 1] - colptr[j], next = colptr[j + 2] - colptr[j + 1];
    const bool joins = count == next + 1 && j + 1 - start_.back() < kMaxWidth &&
                       std::equal(rowind + colptr[j] + 1, rowind + colptr[j + 1], rowind + colptr[j + 1]);
    if (!joins) start_.push_back(j + 1);
  }
  if (n > 0) start_.push_back(n);
  else start_.assign(1, 0);
  const std::int64_t n_super = n_supernodes();
  row_offset_.assign(1, 0);
  block_offset_.assign(1, 0);
  for (std::int64_t s = 0; s < n_super; ++s) {
    const std::int64_t c0 = start_[s], w = start_[s + 1] - c0, last = start_[s + 1] - 1;
    const std::int64_t below = colptr[last + 1] - colptr[last] - 1;
    rows_.insert(rows_.end(), rowind + colptr[last] + 1, rowind + colptr[last + 1]);
    row_offset_.push_back(static_cast<std::int64_t>(rows_.size()));
    block_offset_.push_back(block_offset_.back() + w * w + below * w);
  }
  blocks_.assign(static_cast<std::size_t>(block_offset_.back()), 0.0);
  if (unit_) diagonal_.resize(static_cast<std::size_t>(n));
  for (std::int64_t s = 0; s < n_super; ++s) {
    const std::int64_t c0 = start_[s], w = start_[s + 1] - c0;
    double* diag = blocks_.data() + block_offset_[s];
    double* under = diag + w * w;
    for (std::int64_t j = 0; j < w; ++j) {
      // Column c0 + j: rows c0 + j .. c0 + w − 1 of the block, then the rows below it.
      const double* v = values + colptr[c0 + j];
      for (std::int64_t i = j; i < w; ++i) diag[j * w + i] = v[i - j];
      const double* rest = v + (w - j);
      const std::int64_t below = row_offset_[s + 1] - row_offset_[s];
      for (std::int64_t r = 0; r < below; ++r) under[r * w + j] = rest[r];
      if (unit_) diagonal_[c0 + j] = v[0], diag[j * w + j] = 1.0;
    }
  }
}

namespace {

// Row i of B becomes row from[i]. Large batches move in place, each cycle of the permutation
// through one spare row (no second copy of 100 MB of right-hand sides to fault in); small ones
// through a copy (cycles jump through memory: slower per row than one sequential copy).
void permute_rows(double* B, std::int64_t k, const std::vector<std::int64_t>& from) {
  const std::int64_t n = static_cast<std::int64_t>(from.size());
  if (n * k < (std::int64_t(1) << 20)) {
    std::vector<double> out(static_cast<std::size_t>(n * k));
    for (std::int64_t i = 0; i < n; ++i) std::memcpy(&out[i * k], B + from[i] * k, sizeof(double) * k);
    std::memcpy(B, out.data(), sizeof(double) * out.size());
    return;
  }
  std::vector<bool> done(static_cast<std::size_t>(n), false);
  std::vector<double> spare(static_cast<std::size_t>(k));
  for (std::int64_t start = 0; start < n; ++start) {
    if (done[start] || from[start] == start) continue;
    std::memcpy(spare.data(), B + start * k, sizeof(double) * k);
    std::int64_t i = start;
    for (; from[i] != start; i = from[i]) {
      std::memcpy(B + i * k, B + from[i] * k, sizeof(double) * k);
      done[i] = true;
    }
    std::memcpy(B + i * k, spare.data(), sizeof(double) * k);
    done[i] = true;
  }
}

}  // namespace

void SupernodalFactor::permute(double* B, std::int64_t k) const { permute_rows(B, k, perm_); }

void SupernodalFactor::unpermute(double* B, std::int64_t k) const { permute_rows(B, k, inverse_perm_); }

GEODESIA_WIDE_SIMD
void SupernodalFactor::forward(double* B, std::int64_t k) const {
  for (std::int64_t s = 0; s + 1 < static_cast<std::int64_t>(start_.size()); ++s) {
    const std::int64_t c0 = start_[s], w = start_[s + 1] - c0;
    const double* diag = blocks_.data() + block_offset_[s];
    const double* under = diag + w * w;
    double* X = B + c0 * k;  // the block's w rows
    // A block whose rows are still all zero adds nothing below: a right-hand side with few
    // nonzero rows (the heat method's initial heat) only sweeps their paths to the root.
    if (std::all_of(X, X + w * k, [](double x) { return x == 0.0; })) continue;
    for (std::int64_t j = 0; j < w; ++j) {
      double* xj = X + j * k;
      if (!unit_) {
        const double inverse = 1.0 / diag[j * w + j];
        for (std::int64_t t = 0; t < k; ++t) xj[t] *= inverse;
      }
      for (std::int64_t i = j + 1; i < w; ++i) subtract_scaled(X + i * k, diag[j * w + i], xj, k);
    }
    for (std::int64_t r = row_offset_[s]; r < row_offset_[s + 1]; ++r) {
      double* y = B + static_cast<std::int64_t>(rows_[r]) * k;
      const double* l = under + (r - row_offset_[s]) * w;
      if (k == 1) {  // one right-hand side: a dot product
        double dot = 0;
        for (std::int64_t j = 0; j < w; ++j) dot += l[j] * X[j * k];
        *y -= dot;
      } else {
        subtract_combination<16>(y, l, X, w, k);
      }
    }
  }
}

void SupernodalFactor::scale(double* B, std::int64_t k) const {
  if (!unit_) return;
  for (std::int64_t i = 0; i < n_; ++i) {
    const double inverse = 1.0 / diagonal_[i];
    for (std::int64_t t = 0; t < k; ++t) B[i * k + t] *= inverse;
  }
}

GEODESIA_WIDE_SIMD
void SupernodalFactor::backward(double* B, std::int64_t k) const {
  for (std::int64_t s = static_cast<std::int64_t>(start_.size()) - 2; s >= 0; --s) {
    const std::int64_t c0 = start_[s], w = start_[s + 1] - c0;
    const double* diag = blocks_.data() + block_offset_[s];
    const double* under = diag + w * w;
    double* X = B + c0 * k;
    for (std::int64_t r = row_offset_[s]; r < row_offset_[s + 1]; ++r) {
      const double* y = B + static_cast<std::int64_t>(rows_[r]) * k;
      const double* l = under + (r - row_offset_[s]) * w;
      if (k == 1) {
        subtract_scaled(X, *y, l, w);  // X[j] -= l[j] y: contiguous over j
      } else {
        for (std::int64_t j = 0; j < w; ++j) subtract_scaled(X + j * k, l[j], y, k);
      }
    }
    for (std::int64_t j = w - 1; j >= 0; --j) {
      double* xj = X + j * k;
      for (std::int64_t i = j + 1; i < w; ++i) subtract_scaled(xj, diag[j * w + i], X + i * k, k);
      if (!unit_) {
        const double inverse = 1.0 / diag[j * w + j];
        for (std::int64_t t = 0; t < k; ++t) xj[t] *= inverse;
      }
    }
  }
}

void SupernodalFactor::apply(double* B, std::int64_t k, const char* steps) const {
  for (const char* c = steps; *c; ++c) {
    if (*c == 'p') permute(B, k);
    if (*c == 'f') forward(B, k);
    if (*c == 'd') scale(B, k);
    if (*c == 'b') backward(B, k);
    if (*c == 'u') unpermute(B, k);
  }
}

}  // namespace geodesia
