#include "flip_geodesics.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>

#include "require.h"

namespace geodesia {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kInf = std::numeric_limits<double>::infinity();
enum Side { kLeft = 0, kRight = 1, kCancel = 2 };

}  // namespace

FlipNetwork::FlipNetwork(SignpostTriangulation& tri)
    : tri_(tri), marked_(tri.n_vertices(), 0), keep_side_(tri.n_vertices(), 0) {}

void FlipNetwork::keep_side(index_t v, int side) {
  GEODESIA_REQUIRE(v >= 0 && v < tri_.n_vertices(), "vertex " << v << " is out of range");
  keep_side_[v] = static_cast<signed char>(side > 0 ? 1 : side < 0 ? -1 : 0);
}

void FlipNetwork::mark(index_t v) {
  GEODESIA_REQUIRE(v >= 0 && v < tri_.n_vertices(), "vertex " << v << " is out of range");
  marked_[v] = 1;
}

void FlipNetwork::link(index_t a, index_t b) {
  if (a >= 0) next_[a] = b;
  if (b >= 0) prev_[b] = a;
}

index_t FlipNetwork::new_segment(index_t he, int path, index_t wedge_side) {
  const index_t s = static_cast<index_t>(he_.size());
  he_.push_back(he);
  prev_.push_back(-1);
  next_.push_back(-1);
  path_of_.push_back(path);
  alive_.push_back(1);
  const index_t e = SignpostTriangulation::edge(he);
  std::vector<index_t>& stack = on_edge_[e];
  // Nearest the face of wedge_side: the front for the even halfedge's face, else the back.
  if (wedge_side == 2 * e)
    stack.insert(stack.begin(), s);
  else
    stack.push_back(s);
  return s;
}

void FlipNetwork::kill(index_t s) {
  alive_[s] = 0;
  const index_t e = SignpostTriangulation::edge(he_[s]);
  auto it = on_edge_.find(e);
  if (it == on_edge_.end()) return;
  auto& stack = it->second;
  stack.erase(std::remove(stack.begin(), stack.end(), s), stack.end());
  if (stack.empty()) on_edge_.erase(it);
}

int FlipNetwork::add_path(const std::vector<index_t>& halfedges, bool closed) {
  const int p = n_paths();
  const index_t n_half = 2 * tri_.n_edges();
  GEODESIA_REQUIRE(!halfedges.empty(), "a path needs at least one edge");
  for (std::size_t k = 0; k < halfedges.size(); ++k) {
    const index_t h = halfedges[k];
    GEODESIA_REQUIRE(h >= 0 && h < n_half, "halfedge " << h << " is out of range");
    const index_t nxt = halfedges[(k + 1) % halfedges.size()];
    if (k + 1 < halfedges.size() || closed)
      GEODESIA_REQUIRE(tri_.dest(h) == tri_.origin(nxt), "path edges " << k << " and " << k + 1 << " do not meet");
  }
  head_.push_back(-1);
  closed_.push_back(closed);
  frozen_.push_back(0);
  double total = 0;
  index_t last = -1;
  for (index_t h : halfedges) {
    const index_t s = new_segment(h, p, h);
    link(last, s);
    if (last < 0) head_[p] = s;
    last = s;
    total += tri_.length(SignpostTriangulation::edge(h));
  }
  if (closed) link(last, head_[p]);
  length_.push_back(total);
  initial_length_.push_back(total);
  if (!closed) {
    marked_[tri_.origin(halfedges.front())] = 1;
    marked_[tri_.dest(halfedges.back())] = 1;
  }
  return p;
}

std::vector<index_t> FlipNetwork::halfedges(int p) const {
  std::vector<index_t> out;
  index_t s = head_[p];
  for (std::size_t guard = 0; s >= 0 && guard < he_.size(); ++guard) {
    out.push_back(he_[s]);
    s = next_[s];
    if (s == head_[p]) break;
  }
  return out;
}

void FlipNetwork::sides(index_t s1, index_t s2, double* left, double* right) const {
  const index_t in = SignpostTriangulation::twin(he_[s1]), out = he_[s2];
  const index_t b = tri_.origin(out);
  const double phi_a = tri_.signpost(in), phi_c = tri_.signpost(out);
  if (tri_.on_boundary(b)) {  // the side that would cross the boundary is never shortened
    *left = phi_a >= phi_c ? phi_a - phi_c : kInf;
    *right = phi_c >= phi_a ? phi_c - phi_a : kInf;
    return;
  }
  double l = phi_a - phi_c;
  if (l < 0) l += tri_.total_angle(b);
  *left = l;
  *right = tri_.total_angle(b) - l;
}

void FlipNetwork::push_joint(index_t s1) {
  if (s1 < 0 || !alive_[s1]) return;
  const index_t s2 = next_[s1];
  if (s2 < 0 || s2 == s1 || frozen_[path_of_[s1]]) return;
  const index_t b = tri_.origin(he_[s2]);
  if (marked_[b]) return;
  if (he_[s2] == SignpostTriangulation::twin(he_[s1])) {
    queue_.push({0, s1, s2, kCancel});
    return;
  }
  double left, right;
  sides(s1, s2, &left, &right);
  // A vertex kept on the left lets the curve slide only to its right, and vice versa.
  if (left < kPi - tolerance_ && keep_side_[b] <= 0) queue_.push({left, s1, s2, kLeft});
  if (right < kPi - tolerance_ && keep_side_[b] >= 0) queue_.push({right, s1, s2, kRight});
}

std::vector<index_t> FlipNetwork::fan(index_t start, index_t end) const {
  std::vector<index_t> out{start};
  index_t h = start;
  for (index_t guard = 0; guard < 2 * tri_.n_edges(); ++guard) {
    h = tri_.ccw(h);
    if (h < 0) return {};
    out.push_back(h);
    if (h == end) return out;
    if (h == start) return {};
  }
  return {};
}

bool FlipNetwork::outermost(index_t s, index_t side_halfedge) const {
  const auto it = on_edge_.find(SignpostTriangulation::edge(he_[s]));
  if (it == on_edge_.end() || it->second.empty()) return false;
  return (side_halfedge % 2 == 0 ? it->second.front() : it->second.back()) == s;
}

void FlipNetwork::cancel(index_t s1, index_t s2) {
  const int p = path_of_[s1];
  index_t before = prev_[s1], after = next_[s2];
  length_[p] -= 2 * tri_.length(SignpostTriangulation::edge(he_[s1]));
  kill(s1);
  kill(s2);
  if (before == s2) {  // a two-edge loop that went out and back: nothing is left
    head_[p] = -1;
    length_[p] = 0;
    return;
  }
  link(before, after);
  if (closed_[p])
    head_[p] = before;  // a loop's segments are all linked: before is alive
  else if (before < 0)
    head_[p] = after;   // the path's first segment went
  push_joint(before);
}

bool FlipNetwork::flip_out(const Joint& j, const FlipOptions& o) {
  const index_t he1 = he_[j.s1], he2 = he_[j.s2];
  const index_t start = j.side == kLeft ? he2 : SignpostTriangulation::twin(he1);
  const index_t end = j.side == kLeft ? SignpostTriangulation::twin(he1) : he2;
  std::vector<index_t> wedge = fan(start, end);
  if (wedge.size() < 2) return false;
  for (std::size_t k = 1; k + 1 < wedge.size(); ++k)  // another path inside the wedge: blocked
    if (on_edge_.count(SignpostTriangulation::edge(wedge[k]))) return false;
  const index_t side1 = j.side == kLeft ? he1 : SignpostTriangulation::twin(he1);
  const index_t side2 = j.side == kLeft ? he2 : SignpostTriangulation::twin(he2);
  if (!outermost(j.s1, side1) || !outermost(j.s2, side2)) return false;
  // Flip the wedge's inner edges while any is flippable (its far corner sum < π).
  std::vector<index_t> inner(wedge.begin() + 1, wedge.end() - 1);
  for (std::size_t i = 0; i < inner.size();) {
    const index_t e = SignpostTriangulation::edge(inner[i]);
    if (tri_.flip(e, o.flip_tolerance)) {
      inner.erase(std::remove_if(inner.begin(), inner.end(),
                                 [&](index_t h) { return SignpostTriangulation::edge(h) == e; }),
                  inner.end());
      i = i > 0 ? i - 1 : 0;
    } else {
      ++i;
    }
  }
  wedge = fan(start, end);
  if (wedge.size() < 2) return false;
  // The outer sides of the remaining fan, as halfedges in their fan triangles.
  std::vector<index_t> outer;
  for (std::size_t k = 0; k + 1 < wedge.size(); ++k) outer.push_back(tri_.next(wedge[k]));
  double new_length = 0;
  for (index_t q : outer) new_length += tri_.length(SignpostTriangulation::edge(q));
  const double old_length =
      tri_.length(SignpostTriangulation::edge(he1)) + tri_.length(SignpostTriangulation::edge(he2));
  if (!(new_length < old_length)) return false;  // round-off: leave the joint alone
  // The left fan runs from c back to a: reverse it into the path's direction.
  std::vector<std::pair<index_t, index_t>> chain;  // (path halfedge, fan-side halfedge)
  if (j.side == kLeft) {
    for (auto it = outer.rbegin(); it != outer.rend(); ++it) chain.push_back({SignpostTriangulation::twin(*it), *it});
  } else {
    for (index_t q : outer) chain.push_back({q, q});
  }
  const int p = path_of_[j.s1];
  index_t before = prev_[j.s1], after = next_[j.s2];
  const bool whole_loop = before == j.s2;  // a two-edge loop is replaced entirely
  const bool was_head = head_[p] == j.s1 || head_[p] == j.s2;
  kill(j.s1);
  kill(j.s2);
  if (whole_loop) before = after = -1;
  index_t first = -1, last = -1;
  for (const auto& [h, wedge_side] : chain) {
    const index_t s = new_segment(h, p, wedge_side);
    link(last, s);
    if (first < 0) first = s;
    last = s;
  }
  link(before, first);
  link(last, after);
  if (whole_loop) link(last, first);
  if (was_head || whole_loop) head_[p] = first;
  length_[p] += new_length - old_length;
  if (closed_[p] && length_[p] < o.min_relative_length * initial_length_[p]) frozen_[p] = 1;
  push_joint(before);
  for (index_t s = first;; s = next_[s]) {
    push_joint(s);
    if (s == last) break;
  }
  return true;
}

FlipReport FlipNetwork::shorten(const FlipOptions& o) {
  GEODESIA_REQUIRE(o.angle_tolerance >= 0 && o.angle_tolerance < kPi, "angle_tolerance must be in [0, pi)");
  tolerance_ = o.angle_tolerance;
  const std::int64_t cap = o.max_iterations > 0 ? o.max_iterations : 1000000;
  FlipReport report;
  auto sweep = [&] {
    for (std::size_t s = 0; s < he_.size(); ++s)
      if (alive_[s]) push_joint(static_cast<index_t>(s));
  };
  sweep();
  while (true) {
    bool progressed = false;
    while (!queue_.empty()) {
      if (report.iterations >= cap) {
        report.hit_iteration_cap = true;
        break;
      }
      const Joint j = queue_.top();
      queue_.pop();
      if (!alive_[j.s1] || !alive_[j.s2] || next_[j.s1] != j.s2 || frozen_[path_of_[j.s1]]) continue;
      if (j.side == kCancel) {
        ++report.iterations;
        cancel(j.s1, j.s2);
        progressed = true;
        continue;
      }
      double left, right;
      sides(j.s1, j.s2, &left, &right);
      const double beta = j.side == kLeft ? left : right;
      if (!(beta < kPi - tolerance_)) continue;
      if (std::abs(beta - j.beta) > 1e-12 * (1 + beta)) {  // stale priority: requeue
        queue_.push({beta, j.s1, j.s2, j.side});
        continue;
      }
      ++report.iterations;
      if (flip_out(j, o)) progressed = true;
    }
    if (report.hit_iteration_cap || !progressed) break;
    sweep();  // joints blocked earlier may be free now
    if (queue_.empty()) break;
  }
  while (!queue_.empty()) queue_.pop();
  return report;
}

double FlipNetwork::max_bend(int p) const {
  double worst = 0;
  index_t s = head_[p];
  for (std::size_t guard = 0; s >= 0 && guard < he_.size(); ++guard) {
    const index_t s2 = next_[s];
    if (s2 < 0) break;
    if (!marked_[tri_.origin(he_[s2])]) {  // a one-edge loop's joint joins the edge to itself
      double left, right;
      if (he_[s2] == SignpostTriangulation::twin(he_[s])) {
        left = 0, right = kInf;
      } else {
        sides(s, s2, &left, &right);
      }
      worst = std::max(worst, kPi - std::min(left, right));
    }
    s = s2;
    if (s == head_[p]) break;
  }
  return worst;
}

std::vector<index_t> shortest_edge_path(const SignpostTriangulation& tri, index_t a, index_t b) {
  const index_t n = tri.n_vertices();
  GEODESIA_REQUIRE(a >= 0 && a < n && b >= 0 && b < n, "vertex out of range");
  if (a == b) return {};
  std::vector<double> dist(n, kInf);
  std::vector<index_t> via(n, -1);
  using Item = std::pair<double, index_t>;
  std::priority_queue<Item, std::vector<Item>, std::greater<Item>> heap;
  dist[a] = 0;
  heap.push({0, a});
  while (!heap.empty()) {
    const auto [d, v] = heap.top();
    heap.pop();
    if (d > dist[v]) continue;
    if (v == b) break;
    const index_t start = tri.vertex_halfedge(v);
    if (start < 0) continue;
    index_t h = start;
    for (index_t guard = 0; guard <= 2 * tri.n_edges() && h >= 0; ++guard) {
      const index_t w = tri.dest(h);
      const double nd = d + tri.length(SignpostTriangulation::edge(h));
      if (nd < dist[w]) {
        dist[w] = nd;
        via[w] = h;
        heap.push({nd, w});
      }
      h = tri.ccw(h);
      if (h == start) break;
    }
  }
  if (via[b] < 0) return {};
  std::vector<index_t> path;
  for (index_t v = b; v != a; v = tri.origin(via[v])) path.push_back(via[v]);
  std::reverse(path.begin(), path.end());
  return path;
}

namespace {

// Rolls a checkpointed triangulation back when the query ends, however it ends.
struct RollbackGuard {
  SignpostTriangulation& tri;
  explicit RollbackGuard(SignpostTriangulation& t) : tri(t) { tri.checkpoint(); }
  ~RollbackGuard() { tri.rollback(); }
};

// Halfedges through the vertices in order: each leg is the shared edge (unless `dijkstra`) or a
// shortest edge path.
std::vector<index_t> edge_path_through(const SignpostTriangulation& tri, const std::vector<index_t>& vs,
                                       bool closed, bool dijkstra) {
  std::vector<index_t> hs;
  const std::size_t legs = closed ? vs.size() : vs.size() - 1;
  for (std::size_t k = 0; k < legs; ++k) {
    const index_t a = vs[k], b = vs[(k + 1) % vs.size()];
    if (a == b) continue;
    const index_t direct = dijkstra ? -1 : tri.find_halfedge(a, b);
    std::vector<index_t> leg = direct >= 0 ? std::vector<index_t>{direct} : shortest_edge_path(tri, a, b);
    GEODESIA_REQUIRE(!leg.empty(), "vertex " << b << " cannot be reached from vertex " << a);
    hs.insert(hs.end(), leg.begin(), leg.end());
  }
  return hs;
}

// Path p of the network traced onto the input surface, with its length, bend and vertices.
FlipPathResult traced(const SignpostTriangulation& tri, const FlipNetwork& net, int p) {
  FlipPathResult r;
  const std::vector<index_t> hs = net.halfedges(p);
  r.length = hs.empty() ? 0 : net.length(p);
  r.max_bend = net.max_bend(p);
  for (std::size_t k = 0; k < hs.size(); ++k) {
    bool reached = true;
    std::vector<InputPoint> pts = tri.trace_to_input(hs[k], &reached);
    r.traced = r.traced && reached;
    r.polyline.insert(r.polyline.end(), pts.begin() + (k == 0 ? 0 : 1), pts.end());
    r.vertices.push_back(tri.origin(hs[k]));
  }
  if (!hs.empty()) r.vertices.push_back(tri.dest(hs.back()));
  return r;
}

}  // namespace

FlipQueryResult flip_geodesics(SignpostTriangulation& tri, const std::vector<std::vector<index_t>>& sequences,
                               const std::vector<char>& closed, const std::vector<index_t>& marked, bool dijkstra,
                               const FlipOptions& options, const std::vector<signed char>& keep_side) {
  GEODESIA_REQUIRE(closed.size() == sequences.size(), "one closed flag per path");
  const index_t n = tri.n_vertices();
  // Edge paths first, on the untouched triangulation.
  std::vector<std::vector<index_t>> edge_paths;
  for (std::size_t p = 0; p < sequences.size(); ++p) {
    std::vector<index_t> vs = sequences[p];
    if (closed[p] && vs.size() > 1 && vs.front() == vs.back()) vs.pop_back();
    GEODESIA_REQUIRE(vs.size() >= (closed[p] ? 1u : 2u), "path " << p << " needs at least two vertices");
    for (index_t v : vs) {
      GEODESIA_REQUIRE(v >= 0 && v < n, "vertex " << v << " is out of range [0, " << n << ")");
      GEODESIA_REQUIRE(tri.vertex_halfedge(v) >= 0, "vertex " << v << " is on no face");
    }
    std::vector<index_t> hs = edge_path_through(tri, vs, closed[p], dijkstra);
    GEODESIA_REQUIRE(!hs.empty(), "path " << p << " has no edge (all its vertices are equal)");
    edge_paths.push_back(std::move(hs));
  }
  for (index_t v : marked) GEODESIA_REQUIRE(v >= 0 && v < n, "marked vertex " << v << " is out of range");
  GEODESIA_REQUIRE(keep_side.empty() || keep_side.size() == std::size_t(n), "keep_side needs one entry per vertex");
  const RollbackGuard guard(tri);
  FlipQueryResult result;
  FlipNetwork net(tri);
  for (std::size_t p = 0; p < edge_paths.size(); ++p) net.add_path(edge_paths[p], closed[p]);
  for (index_t v : marked) net.mark(v);
  for (std::size_t v = 0; v < keep_side.size(); ++v)
    if (keep_side[v]) net.keep_side(static_cast<index_t>(v), keep_side[v]);
  result.report = net.shorten(options);
  for (int p = 0; p < net.n_paths(); ++p) result.paths.push_back(traced(tri, net, p));
  return result;
}

std::vector<index_t> FlipNetwork::ordered(int p) const {
  std::vector<index_t> out;
  index_t s = head_[p];
  for (std::size_t guard = 0; s >= 0 && guard < he_.size(); ++guard) {
    out.push_back(s);
    s = next_[s];
    if (s == head_[p]) break;
  }
  return out;
}

index_t FlipNetwork::midpoint(index_t from, index_t to) {
  const std::vector<index_t> segs = ordered(0);
  std::size_t a = 0;
  while (a < segs.size() && tri_.origin(he_[segs[a]]) != from) ++a;
  std::size_t b = a;
  while (b < segs.size() && tri_.dest(he_[segs[b]]) != to) ++b;
  GEODESIA_REQUIRE(b < segs.size(), "bezier: lost a control vertex on the path");
  double total = 0;
  for (std::size_t k = a; k <= b; ++k) total += tri_.length(SignpostTriangulation::edge(he_[segs[k]]));
  double before = 0;
  for (std::size_t k = a; k <= b; ++k) {
    const index_t s = segs[k], he = he_[s], e = SignpostTriangulation::edge(he);
    const double l = tri_.length(e);
    if (before + l < 0.5 * total && k < b) {
      before += l;
      continue;
    }
    const double along = 0.5 * total - before;  // from origin(he)
    // Reuse a vertex that is (relatively) this close; on a boundary edge's outer side use one too.
    const bool outer_boundary = tri_.face(2 * e) < 0;
    if (along <= 1e-4 * total || (outer_boundary && along < 0.5 * l)) return tri_.origin(he);
    if (l - along <= 1e-4 * total || outer_boundary) return tri_.dest(he);
    const index_t e1 = tri_.n_edges();
    const double t = he == 2 * e ? along / l : 1 - along / l;
    const index_t m = tri_.split_edge(e, t);
    marked_.push_back(0);
    keep_side_.push_back(0);
    // The segment becomes two: along 2e the halves are (2e, 2e1); against it (2e1 + 1, 2e + 1).
    const index_t first_he = he == 2 * e ? 2 * e : 2 * e1 + 1, second_he = he == 2 * e ? 2 * e1 : 2 * e + 1;
    const index_t before_s = prev_[s], after_s = next_[s];
    const bool was_head = head_[0] == s;
    kill(s);
    const index_t s1 = new_segment(first_he, 0, first_he), s2 = new_segment(second_he, 0, second_he);
    link(before_s, s1);
    link(s1, s2);
    link(s2, after_s);
    if (was_head) head_[0] = s1;
    return m;
  }
  return to;
}

void FlipNetwork::subdivide(index_t first, index_t last, int rounds, const FlipOptions& o,
                            std::vector<index_t>& on_curve) {
  if (rounds <= 0) return;
  index_t active_first = first, active_last = last;
  index_t curve_point = -1;
  for (int guard = 0; guard < 1 << 20; ++guard) {
    // The marked vertices of the active part, in path order.
    const std::vector<index_t> segs = ordered(0);
    std::vector<index_t> marks;
    bool inside = false;
    for (index_t s : segs) {
      const index_t v = tri_.origin(he_[s]);
      if (v == active_first) inside = true;
      if (inside && marked_[v]) marks.push_back(v);
      if (inside && v == active_last) break;
    }
    if (marks.empty() || marks.back() != active_last) {
      if (!segs.empty() && tri_.dest(he_[segs.back()]) == active_last) marks.push_back(active_last);
    }
    const std::size_t m = marks.size() >= 2 ? marks.size() - 1 : 0;
    if (m == 0) {  // the active part collapsed to one point: it is on the curve
      curve_point = active_first;
      break;
    }
    if (m > 1)
      for (std::size_t k = 1; k + 1 < marks.size(); ++k) marked_[marks[k]] = 0;
    std::vector<index_t> mids;
    for (std::size_t k = 0; k < m; ++k) {
      const index_t mid = midpoint(marks[k], marks[k + 1]);
      marked_[mid] = 1;
      mids.push_back(mid);
    }
    active_first = mids.front(), active_last = mids.back();
    shorten(o);
    if (m == 1) {
      curve_point = mids.front();
      break;
    }
  }
  subdivide(first, curve_point, rounds - 1, o, on_curve);
  on_curve.push_back(curve_point);
  subdivide(curve_point, last, rounds - 1, o, on_curve);
}

std::vector<index_t> FlipNetwork::bezier(int rounds, const FlipOptions& o) {
  GEODESIA_REQUIRE(n_paths() == 1 && !closed_[0], "bezier works on one open path");
  GEODESIA_REQUIRE(rounds >= 0 && rounds <= 12, "subdivisions must be in [0, 12]");
  shorten(o);
  const std::vector<index_t> segs = ordered(0);
  const index_t first = tri_.origin(he_[segs.front()]), last = tri_.dest(he_[segs.back()]);
  std::vector<index_t> on_curve{first};
  subdivide(first, last, rounds, o, on_curve);
  on_curve.push_back(last);
  return on_curve;
}

FlipPathResult flip_bezier(SignpostTriangulation& tri, const std::vector<index_t>& control, int rounds,
                           const FlipOptions& options) {
  GEODESIA_REQUIRE(control.size() >= 2, "a Bézier curve needs at least two control vertices");
  for (std::size_t k = 0; k < control.size(); ++k) {
    GEODESIA_REQUIRE(control[k] >= 0 && control[k] < tri.n_vertices(), "vertex " << control[k] << " is out of range");
    GEODESIA_REQUIRE(k == 0 || control[k] != control[k - 1], "consecutive control vertices must differ");
  }
  const std::vector<index_t> hs = edge_path_through(tri, control, false, true);
  const RollbackGuard guard(tri);
  FlipNetwork net(tri);
  net.add_path(hs, false);
  for (index_t v : control) net.mark(v);
  const std::vector<index_t> on_curve = net.bezier(rounds, options);
  FlipPathResult r = traced(tri, net, 0);
  r.vertices = on_curve;
  // On-curve vertices as input points too (inserted ones have no input index).
  for (index_t v : on_curve) r.curve_points.push_back(tri.input_vertex(v));
  return r;
}

}  // namespace geodesia
