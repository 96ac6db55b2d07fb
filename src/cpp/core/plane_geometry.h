// 2D vectors for triangles laid out in the plane (unfoldings), shared by the propagation and
// tracing code.
#pragma once
#include <algorithm>
#include <cmath>

namespace geodesia {

struct Vec2 {
  double x, y;
};
inline Vec2 operator-(Vec2 a, Vec2 b) { return {a.x - b.x, a.y - b.y}; }
inline Vec2 operator+(Vec2 a, Vec2 b) { return {a.x + b.x, a.y + b.y}; }
inline Vec2 operator*(double s, Vec2 a) { return {s * a.x, s * a.y}; }
inline double dot(Vec2 a, Vec2 b) { return a.x * b.x + a.y * b.y; }
inline double cross(Vec2 a, Vec2 b) { return a.x * b.y - a.y * b.x; }
// sqrt(x² + y²), not std::hypot: the coordinates are mesh-scale (no overflow to guard against) and
// hypot's careful scaling made it a sixth of the exact solver's time.
inline double norm(Vec2 a) { return std::sqrt(a.x * a.x + a.y * a.y); }

// 4 × the area of a triangle with sides a, b, c by Kahan's stable Heron formula (the sides sorted
// x ≥ y ≥ z); 0 when the triangle inequality fails.
inline double four_areas(double a, double b, double c) {
  const double low = std::min(a, b), high = std::max(a, b);  // a sorting network
  const double z = std::min(low, c), mid = std::max(low, c);
  const double y = std::min(high, mid), x = std::max(high, mid);
  const double s16 = (x + (y + z)) * (z - (x - y)) * (z + (x - y)) * (x + (y - z));
  return std::sqrt(std::max(s16, 0.0));
}

// Third corner of a triangle on the left of the directed segment p -> r, at distances
// dp from p and dr from r (law of cosines in the frame of p -> r).
inline Vec2 place_left(Vec2 p, Vec2 r, double dp, double dr) {
  const Vec2 e = r - p;
  const double l = norm(e);
  const double x = (l * l + dp * dp - dr * dr) / (2 * l);
  const double y = std::sqrt(std::max(dp * dp - x * x, 0.0));
  const Vec2 u{e.x / l, e.y / l};
  return {p.x + x * u.x - y * u.y, p.y + x * u.y + y * u.x};
}

}  // namespace geodesia
