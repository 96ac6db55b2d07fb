// The per-face half of one ADMM iteration of the regularised geodesic distance (Edelstein et al.
// 2023, Algorithm 1), fused so that the gradient, the unit-disc projection, the dual update and
// both divergences take one pass over the faces instead of a dozen numpy passes.
#pragma once
#include <cstdint>

namespace geodesia {

// Area-weighted squared norms of one step, Σ_f w_f |·|²: of ∇u − z (the primal residual), of
// ∇u and of the new z (the relative tolerance's scale).
struct AdmmStepNorms {
  double primal = 0, gradient = 0, z = 0;
};

// faces: (F, 3) vertex indices into [0, n); gradient: (F, 3, 2) hat-function gradients in each
// face's 2D frame; face_weight: (F,) area × cover weight; u: (n,). Per face, with g = ∇u:
//   ĝ = relax·g + (1 − relax)·z_f,   z_f ← ĝ + y_f/ρ projected onto the unit disc,   y_f ← y_f + ρ(ĝ − z_f);
// z and y (2F,) are updated in place; div_z, div_y (n,) receive Gᵀ A z and Gᵀ A y of the new values.
AdmmStepNorms admm_gradient_step(const std::int64_t* faces, std::int64_t n_faces, const double* gradient,
                                 const double* face_weight, const double* u, std::int64_t n, double rho,
                                 double relax, double* z, double* y, double* div_z, double* div_y);

}  // namespace geodesia
