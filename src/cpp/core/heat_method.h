// The per-face step of the heat method: X = −∇u/|∇u| and its integrated divergence, fused so
// that many right-hand sides stream through one pass over the faces.
#pragma once
#include <cstdint>

namespace geodesia {

// faces: (F, 3) vertex indices into [0, n); gradient: (F, 3, 2) gradient of each corner's hat
// function in the face's 2D frame; face_weight: (F,) area × cover weight; u: (n, k) row-major.
// Writes div (n, k) = Σ_f face_weight_f · ∇φ_i · X_f. Faces where ∇u = 0 contribute nothing.
void normalized_gradient_divergence(const std::int64_t* faces, std::int64_t n_faces, const double* gradient,
                                    const double* face_weight, const double* u, std::int64_t n,
                                    std::int64_t k, double* div);

}  // namespace geodesia
