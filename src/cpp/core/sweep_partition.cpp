#include "sweep_partition.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

namespace geodesia {
namespace {

constexpr int kRings = 8;
// Wedges around the axis, alternately owned: 2 (a plane) left the macaque's windows 3:2 between
// the threads; 6 splits them evenly, at the price of a longer cut (windows mailed across).
constexpr int kWedges = 6;

struct Wedges {
  double u[3], v[3];  // an orthonormal frame of the plane orthogonal to the axis

  explicit Wedges(const double axis[3]) {
    double a[3], n = std::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
    for (int k = 0; k < 3; ++k) a[k] = axis[k] / n, u[k] = 0;
    u[std::abs(a[0]) < 0.5 ? 0 : 1] = 1;
    const double ua = u[0] * a[0] + u[1] * a[1] + u[2] * a[2];
    for (int k = 0; k < 3; ++k) u[k] -= ua * a[k];
    n = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    for (double& x : u) x /= n;
    v[0] = a[1] * u[2] - a[2] * u[1], v[1] = a[2] * u[0] - a[0] * u[2], v[2] = a[0] * u[1] - a[1] * u[0];
  }
  std::uint8_t side(const double* p) const {
    const double phi = std::atan2(p[0] * v[0] + p[1] * v[1] + p[2] * v[2], p[0] * u[0] + p[1] * u[1] + p[2] * u[2]);
    const int w = std::min(kWedges - 1, static_cast<int>((phi + M_PI) / (2 * M_PI) * kWedges));
    return static_cast<std::uint8_t>(w & 1);
  }
};

}  // namespace

std::vector<std::uint8_t> split_faces_around(const MeshConnectivity& m, const double* positions, const double point[3],
                                             index_t component) {
  const index_t nf = m.n_faces;
  // Face centroids relative to the point, and their distance rings (equal widths).
  std::vector<double> rel(3 * static_cast<std::size_t>(nf));
  std::vector<std::uint8_t> ring(nf);
  double far = 0;
  for (index_t f = 0; f < nf; ++f) {
    double r2 = 0;
    for (int k = 0; k < 3; ++k) {
      double c = 0;
      for (int i = 0; i < 3; ++i) c += positions[3 * static_cast<std::size_t>(m.faces[3 * f + i]) + k];
      rel[3 * f + k] = c / 3 - point[k];
      r2 += rel[3 * f + k] * rel[3 * f + k];
    }
    if (m.face_component[f] == component) far = std::max(far, r2);
  }
  far = std::sqrt(far);
  for (index_t f = 0; f < nf; ++f) {
    const double* p = &rel[3 * static_cast<std::size_t>(f)];
    const double r = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    ring[f] = static_cast<std::uint8_t>(std::min(kRings - 1, far > 0 ? static_cast<int>(kRings * r / far) : 0));
  }
  // The axis: one of the 13 directions of a cube's faces, edges and corners (one of each
  // opposite pair), the one whose wedges split the rings most evenly (on a sample of the faces).
  double best[3] = {1, 0, 0};
  long best_cost = -1;
  for (int a = -1; a <= 1; ++a)
    for (int b = -1; b <= 1; ++b)
      for (int c = -1; c <= 1; ++c) {
        if (!(a > 0 || (a == 0 && (b > 0 || (b == 0 && c > 0))))) continue;
        const double axis[3] = {double(a), double(b), double(c)};
        const Wedges wedges(axis);
        long balance[kRings] = {};
        for (index_t f = 0; f < nf; f += 8)
          if (m.face_component[f] == component) balance[ring[f]] += wedges.side(&rel[3 * static_cast<std::size_t>(f)]) ? 1 : -1;
        long cost = 0;
        for (long x : balance) cost += std::labs(x);
        if (best_cost < 0 || cost < best_cost) best_cost = cost, std::copy(axis, axis + 3, best);
      }
  const Wedges wedges(best);
  std::vector<std::uint8_t> side(nf);
  for (index_t f = 0; f < nf; ++f) side[f] = wedges.side(&rel[3 * static_cast<std::size_t>(f)]);
  return side;
}

}  // namespace geodesia
