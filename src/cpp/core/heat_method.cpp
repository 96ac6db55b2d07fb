#include "heat_method.h"

#include <algorithm>
#include <cmath>
#include <vector>

#include "require.h"

namespace geodesia {

void normalized_gradient_divergence(const std::int64_t* faces, std::int64_t n_faces, const double* gradient,
                                    const double* face_weight, const double* u, std::int64_t n,
                                    std::int64_t k, double* div) {
  GEODESIA_REQUIRE(n_faces >= 0 && n >= 0 && k >= 1, "invalid sizes");
  for (std::int64_t j = 0; j < 3 * n_faces; ++j)
    GEODESIA_REQUIRE(faces[j] >= 0 && faces[j] < n, "face corner " << j << " = " << faces[j] << " is out of range");
  std::fill(div, div + n * k, 0.0);
  std::vector<double> gx(k), gy(k);
  for (std::int64_t f = 0; f < n_faces; ++f) {
    const std::int64_t* v = faces + 3 * f;
    const double* g = gradient + 6 * f;
    const double* u0 = u + v[0] * k;
    const double* u1 = u + v[1] * k;
    const double* u2 = u + v[2] * k;
    for (std::int64_t c = 0; c < k; ++c) {
      const double x = g[0] * u0[c] + g[2] * u1[c] + g[4] * u2[c];
      const double y = g[1] * u0[c] + g[3] * u1[c] + g[5] * u2[c];
      const double norm = std::sqrt(x * x + y * y);
      const double scale = norm > 0 && std::isfinite(norm) ? -face_weight[f] / norm : 0.0;
      gx[c] = x * scale;
      gy[c] = y * scale;
    }
    for (int i = 0; i < 3; ++i) {
      double* out = div + v[i] * k;
      const double a = g[2 * i], b = g[2 * i + 1];
      for (std::int64_t c = 0; c < k; ++c) out[c] += a * gx[c] + b * gy[c];
    }
  }
}

}  // namespace geodesia
