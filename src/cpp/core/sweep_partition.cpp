#include "sweep_partition.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>

#include "split_range.h"

namespace geodesia {
namespace {

constexpr int kRings = 8;
constexpr std::int64_t kParallelFaces = std::int64_t(1) << 15;  // two threads from this many faces

// Six 60° wedges around an axis, alternately owned (two — one plane — left the macaque's windows
// 3:2 between the threads; six split them evenly, for a longer cut to mail windows across). Three
// planes through the axis cut space into the wedges, and crossing a plane steps to a neighbouring
// wedge: the wedge's parity is the parity of the sides, no angles needed.
struct Wedges {
  double normal[3][3];

  explicit Wedges(const double axis[3]) {
    double a[3], u[3] = {0, 0, 0};
    double n = std::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
    for (int k = 0; k < 3; ++k) a[k] = axis[k] / n;
    u[std::abs(a[0]) < 0.5 ? 0 : 1] = 1;  // (u, v): an orthonormal frame orthogonal to the axis
    const double ua = u[0] * a[0] + u[1] * a[1] + u[2] * a[2];
    for (int k = 0; k < 3; ++k) u[k] -= ua * a[k];
    n = std::sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2]);
    for (double& x : u) x /= n;
    const double v[3] = {a[1] * u[2] - a[2] * u[1], a[2] * u[0] - a[0] * u[2], a[0] * u[1] - a[1] * u[0]};
    for (int i = 0; i < 3; ++i) {  // normals at 0°, 60° and 120° in the (u, v) plane
      const double c = std::cos(i * M_PI / 3), s = std::sin(i * M_PI / 3);
      for (int k = 0; k < 3; ++k) normal[i][k] = c * u[k] + s * v[k];
    }
  }
  std::uint8_t side(const double* p) const {
    int parity = 0;
    for (const double* q : normal) parity ^= q[0] * p[0] + q[1] * p[1] + q[2] * p[2] > 0;
    return static_cast<std::uint8_t>(parity);
  }
};

}  // namespace

std::vector<std::uint8_t> split_faces_around(const MeshConnectivity& m, const double* positions, const double point[3],
                                             index_t component) {
  const index_t nf = m.n_faces;
  // Face centroids relative to the point, and how far the farthest of the component's lies (on
  // two threads: this runs before every two-thread sweep).
  std::vector<double> rel(3 * static_cast<std::size_t>(nf));
  double half_far[2] = {0, 0};
  for_halves(nf, kParallelFaces, [&](std::int64_t begin, std::int64_t end, int half) {
    double far2 = 0;
    for (std::int64_t f = begin; f < end; ++f) {
      double r2 = 0;
      for (int k = 0; k < 3; ++k) {
        double c = 0;
        for (int i = 0; i < 3; ++i) c += positions[3 * static_cast<std::size_t>(m.faces[3 * f + i]) + k];
        rel[3 * f + k] = c / 3 - point[k];
        r2 += rel[3 * f + k] * rel[3 * f + k];
      }
      if (m.face_component[f] == component) far2 = std::max(far2, r2);
    }
    half_far[half] = far2;
  });
  const double far = std::sqrt(std::max(half_far[0], half_far[1]));
  auto ring_of = [&](index_t f) {
    const double* p = &rel[3 * static_cast<std::size_t>(f)];
    const double r = std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
    return std::min(kRings - 1, far > 0 ? static_cast<int>(kRings * r / far) : 0);
  };
  // The axis: one of the 13 directions of a cube's faces, edges and corners (one of each
  // opposite pair), the one whose wedges split the rings most evenly (on a sample of the faces,
  // every axis weighed in one pass over it).
  std::vector<Wedges> candidates;
  for (int a = -1; a <= 1; ++a)
    for (int b = -1; b <= 1; ++b)
      for (int c = -1; c <= 1; ++c) {
        if (!(a > 0 || (a == 0 && (b > 0 || (b == 0 && c > 0))))) continue;
        const double axis[3] = {double(a), double(b), double(c)};
        candidates.emplace_back(axis);
      }
  std::vector<long> balance(candidates.size() * kRings, 0);
  for (index_t f = 0; f < nf; f += 8) {
    if (m.face_component[f] != component) continue;
    const int ring = ring_of(f);
    const double* p = &rel[3 * static_cast<std::size_t>(f)];
    for (std::size_t a = 0; a < candidates.size(); ++a) balance[a * kRings + ring] += candidates[a].side(p) ? 1 : -1;
  }
  std::size_t best = 0;
  long best_cost = -1;
  for (std::size_t a = 0; a < candidates.size(); ++a) {
    long cost = 0;
    for (int r = 0; r < kRings; ++r) cost += std::labs(balance[a * kRings + r]);
    if (best_cost < 0 || cost < best_cost) best_cost = cost, best = a;
  }
  const Wedges& wedges = candidates[best];
  std::vector<std::uint8_t> side(nf);
  for_halves(nf, kParallelFaces, [&](std::int64_t begin, std::int64_t end, int) {
    for (std::int64_t f = begin; f < end; ++f) side[f] = wedges.side(&rel[3 * static_cast<std::size_t>(f)]);
  });
  return side;
}

}  // namespace geodesia
