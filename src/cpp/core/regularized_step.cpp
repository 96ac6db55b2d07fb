#include "regularized_step.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "require.h"
#include "split_range.h"

namespace geodesia {

namespace {
// Below, waking the helper and the second core's availability cost about what half a pass saves
// (5,856-12,946 faces: no gain measured; 52k faces 10 % an iteration).
constexpr std::int64_t kParallelFaces = 20000;
}  // namespace

AdmmGradientStep::AdmmGradientStep(const std::int64_t* faces, std::int64_t n_faces, const double* gradient,
                                   const double* face_weight, const double* vertex_weight, std::int64_t n) {
  GEODESIA_REQUIRE(n_faces >= 0 && n >= 0 && n <= std::numeric_limits<std::int32_t>::max(), "invalid sizes");
  faces_.resize(n_faces);
  for (std::int64_t f = 0; f < n_faces; ++f) {
    Face& face = faces_[f];
    for (int c = 0; c < 3; ++c) {
      const std::int64_t v = faces[3 * f + c];
      GEODESIA_REQUIRE(v >= 0 && v < n, "face corner " << 3 * f + c << " = " << v << " is out of range");
      face.vertex[c] = static_cast<std::int32_t>(v);
    }
    for (int c = 0; c < 4; ++c) face.gradient[c] = gradient[6 * f + c];  // corners 0 and 1
    face.weight = face_weight[f];
  }
  scratch_.resize(4 * n);
  inv_vertex_weight_.resize(n);
  for (std::int64_t i = 0; i < n; ++i) {
    GEODESIA_REQUIRE(vertex_weight[i] > 0 && std::isfinite(vertex_weight[i]),
                     "vertex weight " << i << " = " << vertex_weight[i] << " is not positive");
    inv_vertex_weight_[i] = 1.0 / vertex_weight[i];
  }
}

AdmmStepNorms AdmmGradientStep::step(const double* u, double rho, double relax, double* z, double* y,
                                     double* div_z, double* div_y, const double* b, double rhs_scale,
                                     double* rhs) const {
  GEODESIA_REQUIRE((b == nullptr) == (rhs == nullptr) && std::isfinite(rhs_scale), "b and rhs come together");
  GEODESIA_REQUIRE(std::isfinite(rho) && rho > 0 && std::isfinite(relax), "rho must be > 0, relax finite");
  const std::int64_t nf = n_faces(), n = n_vertices();
  const double inv_rho = 1.0 / rho;
  // Two halves of the faces on two threads (an iteration is this pass and one back-substitution,
  // which is single-threaded): each half scatters into divergences of its own, summed below.
  std::lock_guard<std::mutex> lock(scratch_mutex_);
  double* div = scratch_.data();  // per half: Gᵀ A z, Gᵀ A y
  AdmmStepNorms half_norms[2];
  bool split = false;  // whether the upper half ran on its own (else half 0 took every face)
  helper_.for_halves(nf, kParallelFaces, [&](std::int64_t begin, std::int64_t end, int half) {
    if (half == 1) split = true;
    double* new_div_z = div + 2 * half * n;
    double* new_div_y = new_div_z + n;
    std::fill(new_div_z, new_div_z + 2 * n, 0.0);
    AdmmStepNorms norms;  // a local: the two halves' records share a cache line
    for (std::int64_t f = begin; f < end; ++f) {
      const Face& face = faces_[f];
      const std::int32_t* v = face.vertex;
      const double* g = face.gradient;
      const double g2x = -(g[0] + g[2]), g2y = -(g[1] + g[3]);
      const double u0 = u[v[0]], u1 = u[v[1]], u2 = u[v[2]];
      const double gx = g[0] * u0 + g[2] * u1 + g2x * u2;
      const double gy = g[1] * u0 + g[3] * u1 + g2y * u2;
      double* zf = z + 2 * f;
      double* yf = y + 2 * f;
      const double hx = relax * gx + (1 - relax) * zf[0];
      const double hy = relax * gy + (1 - relax) * zf[1];
      double px = hx + yf[0] * inv_rho, py = hy + yf[1] * inv_rho;
      const double scale = 1.0 / std::sqrt(std::max(px * px + py * py, 1.0));  // onto the unit disc
      px *= scale;
      py *= scale;
      zf[0] = px;
      zf[1] = py;
      yf[0] += rho * (hx - px);
      yf[1] += rho * (hy - py);
      const double w = face.weight;
      norms.primal += w * ((gx - px) * (gx - px) + (gy - py) * (gy - py));
      norms.gradient += w * (gx * gx + gy * gy);
      norms.z += w * (px * px + py * py);
      const double wzx = w * px, wzy = w * py, wyx = w * yf[0], wyy = w * yf[1];
      new_div_z[v[0]] += g[0] * wzx + g[1] * wzy;
      new_div_y[v[0]] += g[0] * wyx + g[1] * wyy;
      new_div_z[v[1]] += g[2] * wzx + g[3] * wzy;
      new_div_y[v[1]] += g[2] * wyx + g[3] * wyy;
      new_div_z[v[2]] += g2x * wzx + g2y * wzy;
      new_div_y[v[2]] += g2x * wyx + g2y * wyy;
    }
    half_norms[half] = norms;
  });
  AdmmStepNorms norms;
  norms.primal = half_norms[0].primal + half_norms[1].primal;
  norms.gradient = half_norms[0].gradient + half_norms[1].gradient;
  norms.z = half_norms[0].z + half_norms[1].z;
  const double *dz0 = div, *dy0 = dz0 + n, *dz1 = dy0 + n, *dy1 = dz1 + n;
  for (std::int64_t i = 0; i < n; ++i) {
    const double new_z = split ? dz0[i] + dz1[i] : dz0[i];
    const double change = new_z - div_z[i];
    div_y[i] = split ? dy0[i] + dy1[i] : dy0[i];
    norms.div_z_change += change * change * inv_vertex_weight_[i];
    norms.div_y += div_y[i] * div_y[i] * inv_vertex_weight_[i];
    div_z[i] = new_z;
    if (rhs) rhs[i] = rhs_scale * (b[i] - div_y[i] + rho * new_z);
  }
  return norms;
}

}  // namespace geodesia
