#include "graph_distance.h"

#include <cmath>
#include <queue>
#include <utility>

#include "require.h"

namespace geodesia {

EdgeGraph::EdgeGraph(std::vector<index_t> offsets, std::vector<index_t> neighbors,
                     std::vector<index_t> edge_ids, std::vector<double> weights)
    : offsets_(std::move(offsets)), neighbors_(std::move(neighbors)) {
  GEODESIA_REQUIRE(!offsets_.empty() && offsets_.front() == 0, "graph offsets must start at 0");
  const index_t n = n_vertices();
  for (index_t v = 0; v < n; ++v)
    GEODESIA_REQUIRE(offsets_[v] <= offsets_[v + 1], "graph offsets decrease at vertex " << v);
  GEODESIA_REQUIRE(static_cast<std::size_t>(offsets_.back()) == neighbors_.size() &&
                       neighbors_.size() == edge_ids.size(),
                   "graph arrays have inconsistent sizes");
  entry_weights_.resize(neighbors_.size());
  for (std::size_t k = 0; k < neighbors_.size(); ++k) {
    GEODESIA_REQUIRE(neighbors_[k] >= 0 && neighbors_[k] < n,
                     "graph neighbour " << neighbors_[k] << " is out of range");
    const index_t e = edge_ids[k];
    GEODESIA_REQUIRE(e >= 0 && static_cast<std::size_t>(e) < weights.size(),
                     "graph edge id " << e << " is out of range");
    const double w = weights[e];
    GEODESIA_REQUIRE(std::isfinite(w) && w >= 0, "edge weight " << e << " is " << w);
    entry_weights_[k] = w;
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

  using Entry = std::pair<double, index_t>;  // (distance, vertex): ties broken by vertex id
  std::priority_queue<Entry, std::vector<Entry>, std::greater<Entry>> heap;
  for (const DijkstraSeed& s : seeds) {
    GEODESIA_REQUIRE(s.vertex >= 0 && s.vertex < n, "seed vertex " << s.vertex << " is out of range");
    GEODESIA_REQUIRE(std::isfinite(s.distance) && s.distance >= 0,
                     "seed distance " << s.distance << " is invalid");
    if (s.distance > options.max_distance) continue;
    if (s.distance < r.distance[s.vertex] ||
        (s.distance == r.distance[s.vertex] && s.label < r.label[s.vertex])) {
      r.distance[s.vertex] = s.distance;
      r.label[s.vertex] = s.label;
      heap.emplace(s.distance, s.vertex);
    }
  }

  std::vector<char> is_target, settled(n, 0);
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
  const auto& neighbors = graph.neighbors();
  const auto& weights = graph.entry_weights();
  while (!heap.empty()) {
    const auto [d, v] = heap.top();
    heap.pop();
    if (settled[v] || d > r.distance[v]) continue;  // stale entry
    settled[v] = 1;
    if (!is_target.empty() && is_target[v] && --targets_left == 0) break;
    for (index_t k = offsets[v]; k < offsets[v + 1]; ++k) {
      const index_t w = neighbors[k];
      const double nd = d + weights[k];
      if (nd < r.distance[w] && nd <= options.max_distance) {
        r.distance[w] = nd;
        r.predecessor[w] = v;
        r.label[w] = r.label[v];
        heap.emplace(nd, w);
      }
    }
  }
  // With an early stop, tentative (unsettled) distances are upper bounds, not answers.
  if (!is_target.empty()) {
    for (index_t v = 0; v < n; ++v)
      if (!settled[v]) {
        r.distance[v] = inf;
        r.predecessor[v] = -1;
        r.label[v] = -1;
      }
  }
  return r;
}

}  // namespace geodesia
