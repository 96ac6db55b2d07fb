// ThreadSanitizer driver: Riemannian 2D marching with its stencils built ring by ring on a
// second thread (a turning metric: many irregular nodes; a strong one; a target stop; a bad
// tensor met by the ring builder), each compared with the whole set-up run first.
#include <cmath>
#include <cstdio>
#include <vector>
#include "grid_anisotropic.h"
using namespace geodesia;
int main() {
  for (int variant = 0; variant < 4; ++variant) {
    const int n0 = 230, n1 = 210;
    std::vector<double> H(4 * n0 * n1);
    const double kappa = variant == 1 ? 30 : 8;
    for (int i = 0; i < n0; ++i)
      for (int j = 0; j < n1; ++j) {
        double th = 1.5 * M_PI * (double(i) / n0 + 0.6 * j / n1), c = cos(th), s = sin(th);
        double* h = &H[4 * (i * n1 + j)];
        h[0] = c * c + kappa * s * s, h[3] = s * s + kappa * c * c, h[1] = h[2] = (1 - kappa) * c * s;
      }
    if (variant == 3) { double* h = &H[4 * (200 * n1 + 5)]; h[1] = 0.3; h[2] = 0.1; }
    AnisotropicGridOptions o;
    o.dim = 2; o.shape[0] = n0; o.shape[1] = n1; o.metric = H.data();
    if (variant == 2) o.targets = {120 * n1 + 100};
    std::vector<GridSeedPoint> seeds = {{{115.3, 100.2, 0}, 0}};
    try {
      auto r = anisotropic_grid_fast_marching(seeds, o);
      o.rings = false;
      auto q = anisotropic_grid_fast_marching(seeds, o);
      int diff = 0;
      for (size_t i = 0; i < r.distance.size(); ++i) diff += r.distance[i] != q.distance[i];
      printf("variant %d in_rings %d accepted %ld diff %d\n", variant, r.in_rings, (long)r.accepted, diff);
      if (!r.in_rings || diff) return 1;
    } catch (const std::exception& e) {
      printf("variant %d error: %s\n", variant, e.what());
      if (variant != 3) return 1;
    }
  }
}
