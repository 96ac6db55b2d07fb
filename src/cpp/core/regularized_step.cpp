#include "regularized_step.h"

#include <algorithm>
#include <cmath>

#include "require.h"

namespace geodesia {

AdmmStepNorms admm_gradient_step(const std::int64_t* faces, std::int64_t n_faces, const double* gradient,
                                 const double* face_weight, const double* u, std::int64_t n, double rho,
                                 double relax, double* z, double* y, double* div_z, double* div_y) {
  GEODESIA_REQUIRE(n_faces >= 0 && n >= 0, "invalid sizes");
  GEODESIA_REQUIRE(std::isfinite(rho) && rho > 0 && std::isfinite(relax), "rho must be > 0, relax finite");
  for (std::int64_t j = 0; j < 3 * n_faces; ++j)
    GEODESIA_REQUIRE(faces[j] >= 0 && faces[j] < n, "face corner " << j << " = " << faces[j] << " is out of range");
  std::fill(div_z, div_z + n, 0.0);
  std::fill(div_y, div_y + n, 0.0);
  AdmmStepNorms norms;
  const double inv_rho = 1.0 / rho;
  // Memory-bound (about 140 bytes per face read or written): one pass is the point.
  for (std::int64_t f = 0; f < n_faces; ++f) {
    const std::int64_t* v = faces + 3 * f;
    const double* g = gradient + 6 * f;
    const double u0 = u[v[0]], u1 = u[v[1]], u2 = u[v[2]];
    const double gx = g[0] * u0 + g[2] * u1 + g[4] * u2;
    const double gy = g[1] * u0 + g[3] * u1 + g[5] * u2;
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
    const double w = face_weight[f];
    norms.primal += w * ((gx - px) * (gx - px) + (gy - py) * (gy - py));
    norms.gradient += w * (gx * gx + gy * gy);
    norms.z += w * (px * px + py * py);
    const double wzx = w * px, wzy = w * py, wyx = w * yf[0], wyy = w * yf[1];
    for (int i = 0; i < 3; ++i) {
      div_z[v[i]] += g[2 * i] * wzx + g[2 * i + 1] * wzy;
      div_y[v[i]] += g[2 * i] * wyx + g[2 * i + 1] * wyy;
    }
  }
  return norms;
}

}  // namespace geodesia
