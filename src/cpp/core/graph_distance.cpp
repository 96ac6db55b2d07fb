#include "graph_distance.h"

#include <cmath>
#include <utility>

#include "indexed_heap.h"
#include "require.h"

namespace geodesia {

EdgeGraph::EdgeGraph(std::vector<index_t> offsets, std::vector<index_t> neighbors,
                     std::vector<index_t> edge_ids, std::vector<double> weights)
    : offsets_(std::move(offsets)) {
  GEODESIA_REQUIRE(!offsets_.empty() && offsets_.front() == 0, "graph offsets must start at 0");
  const index_t n = n_vertices();
  for (index_t v = 0; v < n; ++v)
    GEODESIA_REQUIRE(offsets_[v] <= offsets_[v + 1], "graph offsets decrease at vertex " << v);
  GEODESIA_REQUIRE(static_cast<std::size_t>(offsets_.back()) == neighbors.size() &&
                       neighbors.size() == edge_ids.size(),
                   "graph arrays have inconsistent sizes");
  arcs_.resize(neighbors.size());
  for (std::size_t k = 0; k < neighbors.size(); ++k) {
    GEODESIA_REQUIRE(neighbors[k] >= 0 && neighbors[k] < n,
                     "graph neighbour " << neighbors[k] << " is out of range");
    const index_t e = edge_ids[k];
    GEODESIA_REQUIRE(e >= 0 && static_cast<std::size_t>(e) < weights.size(),
                     "graph edge id " << e << " is out of range");
    const double w = weights[e];
    GEODESIA_REQUIRE(std::isfinite(w) && w >= 0, "edge weight " << e << " is " << w);
    arcs_[k] = {w, neighbors[k]};
  }
}

EdgeGraph EdgeGraph::from_mesh(const MeshConnectivity& mesh, const double* edge_weights,
                               std::int64_t n_weights) {
  GEODESIA_REQUIRE(n_weights == mesh.n_edges(),
                   "expected " << mesh.n_edges() << " edge weights, got " << n_weights);
  return EdgeGraph(mesh.vertex_offsets, mesh.vertex_neighbors, mesh.vertex_neighbor_edges,
                   std::vector<double>(edge_weights, edge_weights + n_weights));
}

DijkstraResult dijkstra(const EdgeGraph& graph, const std::vector<DijkstraSeed>& seeds,
                        const DijkstraOptions& options) {
  const index_t n = graph.n_vertices();
  const double inf = std::numeric_limits<double>::infinity();
  GEODESIA_REQUIRE(!(options.max_distance < 0), "max_distance must be >= 0");
  DijkstraResult r;
  r.distance.assign(n, inf);
  r.predecessor.assign(n, -1);
  r.label.assign(n, -1);

  // Seeds: the smallest initial distance wins (then the smallest label), and keeps its label.
  IndexedHeap<index_t> heap(static_cast<std::size_t>(n));
  for (const DijkstraSeed& s : seeds) {
    GEODESIA_REQUIRE(s.vertex >= 0 && s.vertex < n, "seed vertex " << s.vertex << " is out of range");
    GEODESIA_REQUIRE(std::isfinite(s.distance) && s.distance >= 0,
                     "seed distance " << s.distance << " is invalid");
    if (s.distance > options.max_distance) continue;
    index_t& label = r.label[s.vertex];  // a seed's own label, until a shorter path replaces it
    if (s.distance < r.distance[s.vertex] || (s.distance == r.distance[s.vertex] && s.label < label)) {
      r.distance[s.vertex] = s.distance;
      label = s.label;
      heap.push_or_decrease(s.vertex, s.distance + options.heuristic(s.vertex));
    }
  }

  std::vector<char> is_target;
  std::size_t targets_left = 0;
  if (!options.targets.empty()) {
    is_target.assign(n, 0);
    for (index_t t : options.targets) {
      GEODESIA_REQUIRE(t >= 0 && t < n, "target vertex " << t << " is out of range");
      if (!is_target[t]) ++targets_left;
      is_target[t] = 1;
    }
  }

  const auto& offsets = graph.offsets();
  const auto& arcs = graph.arcs();
  const bool guided = options.heuristic.kind != Heuristic::kNone;
  std::vector<double> bound;  // the heuristic per vertex, computed once when first reached
  if (guided) bound.assign(n, -1.0);
  while (!heap.empty()) {
    const index_t v = heap.pop().second;
    const double d = r.distance[v];
    ++r.settled;
#if defined(__GNUC__)
    // The next vertex to settle is usually the new top: fetch its arcs while relaxing v's.
    if (!heap.empty()) __builtin_prefetch(arcs.data() + offsets[heap.top()]);
#endif
    // The label follows the tree: set once, when the vertex is settled.
    const index_t p = r.predecessor[v];
    if (p >= 0) r.label[v] = r.label[p];
    if (!is_target.empty() && is_target[v] && --targets_left == 0) break;
    for (index_t k = offsets[v]; k < offsets[v + 1]; ++k) {
      const index_t w = arcs[k].to;
      const double nd = d + arcs[k].weight;
      // Settled vertices never pass this test: weights are >= 0 and the heuristic is consistent.
      if (nd < r.distance[w] && nd <= options.max_distance) {
        r.distance[w] = nd;
        r.predecessor[w] = v;
        double key = nd;
        if (guided) {
          if (bound[w] < 0) bound[w] = options.heuristic(w);
          key += bound[w];
        }
        heap.push_or_decrease(w, key);
      }
    }
  }
  // After an early stop, what is left in the heap is tentative (an upper bound, not an answer).
  if (!heap.empty())
    for (index_t v = 0; v < n; ++v)
      if (heap.contains(v)) {
        r.distance[v] = inf;
        r.predecessor[v] = -1;
        r.label[v] = -1;
      }
  return r;
}

}  // namespace geodesia
