// The per-face half of one ADMM iteration of the regularised geodesic distance (Edelstein et al.
// 2023, Algorithm 1), fused so that the gradient, the unit-disc projection, the dual update, both
// divergences and the residual norms take one pass over the faces instead of a dozen numpy passes.
#pragma once
#include <cstdint>
#include <mutex>
#include <vector>

#include "split_range.h"

namespace geodesia {

// Squared norms of one step: area-weighted over faces, Σ_f w_f |·|², of ∇u − z (the primal
// residual), ∇u and the new z; and over vertices, Σ_i |·|²/b_i, of the change of Gᵀ A z (the dual
// residual / ρ) and of Gᵀ A y (the dual tolerance's scale).
struct AdmmStepNorms {
  double primal = 0, gradient = 0, z = 0, div_z_change = 0, div_y = 0;
};

class AdmmGradientStep {
 public:
  // faces: (F, 3) vertex indices into [0, n); gradient: (F, 3, 2) hat-function gradients in each
  // face's 2D frame; face_weight: (F,) area × cover weight; vertex_weight: (n,) b_i > 0.
  // Validated and copied once (the per-iteration pass then reads less memory).
  AdmmGradientStep(const std::int64_t* faces, std::int64_t n_faces, const double* gradient,
                   const double* face_weight, const double* vertex_weight, std::int64_t n);

  // Per face, with g = ∇u:  ĝ = relax·g + (1 − relax)·z_f,  z_f ← ĝ + y_f/ρ projected onto the
  // unit disc,  y_f ← y_f + ρ(ĝ − z_f).  z, y (2F,) are updated in place; div_z (n,) holds Gᵀ A z
  // of the old z on entry and of the new one on return; div_y (n,) receives Gᵀ A y. With `rhs`,
  // also the next u-step's right-hand side at this ρ, rhs = rhs_scale·(b − Gᵀ A y + ρ Gᵀ A z)
  // (b: (n,)), in the same pass over the vertices. From 20,000 faces the pass runs on two
  // threads (halves of the faces; the helper is kept between calls).
  AdmmStepNorms step(const double* u, double rho, double relax, double* z, double* y, double* div_z,
                     double* div_y, const double* b = nullptr, double rhs_scale = 1, double* rhs = nullptr) const;

  std::int64_t n_faces() const { return static_cast<std::int64_t>(faces_.size()); }
  std::int64_t n_vertices() const { return static_cast<std::int64_t>(inv_vertex_weight_.size()); }

 private:
  // What the pass reads about a face, in one record (one stream instead of three).
  struct Face {
    double gradient[4];      // corners 0 and 1; corner 2's is −(∇φ₀ + ∇φ₁)
    double weight;
    std::int32_t vertex[3];
  };
  std::vector<Face> faces_;
  std::vector<double> inv_vertex_weight_;  // (n,)
  mutable HelperThread helper_;            // the pass's second half, on every iteration
  mutable std::vector<double> scratch_;    // (4n,): each half's divergences
  mutable std::mutex scratch_mutex_;       // one step at a time uses them
};

}  // namespace geodesia
