// Dijkstra's algorithm on the edge graph of a mesh (or any graph in CSR form).
#pragma once
#include <cstdint>
#include <limits>
#include <vector>

#include "heuristic.h"
#include "mesh_connectivity.h"

namespace geodesia {

// An undirected graph with non-negative edge weights, in CSR form, validated at construction.
class EdgeGraph {
 public:
  // offsets: n + 1 entries; neighbors/edge_ids: offsets[n] entries; weights: one per edge id.
  EdgeGraph(std::vector<index_t> offsets, std::vector<index_t> neighbors,
            std::vector<index_t> edge_ids, std::vector<double> weights);

  // The edge graph of a mesh with the given per-edge weights (usually edge lengths).
  static EdgeGraph from_mesh(const MeshConnectivity& mesh, const double* edge_weights,
                             std::int64_t n_weights);

  // One CSR entry: the neighbour with the weight of the joining edge next to it, for locality.
  struct Arc {
    double weight;
    index_t to;
  };

  index_t n_vertices() const { return static_cast<index_t>(offsets_.size()) - 1; }
  const std::vector<index_t>& offsets() const { return offsets_; }
  const std::vector<Arc>& arcs() const { return arcs_; }

 private:
  std::vector<index_t> offsets_;
  std::vector<Arc> arcs_;
};

struct DijkstraSeed {
  index_t vertex;
  double distance;  // initial distance (>= 0), e.g. from a face point to a corner
  index_t label;    // which source this seed belongs to
};

struct DijkstraOptions {
  double max_distance = std::numeric_limits<double>::infinity();  // stop beyond this distance
  std::vector<index_t> targets;  // stop once all of these are settled (empty: no early stop)
  Heuristic heuristic;           // A*: order by distance + lower bound to the (single) target
};

struct DijkstraResult {
  std::vector<double> distance;     // inf where not reached
  std::vector<index_t> predecessor; // -1 at seeds and unreached vertices
  std::vector<index_t> label;       // source label of the nearest seed, -1 where not reached
  std::int64_t settled = 0;         // vertices settled (visited)
};

DijkstraResult dijkstra(const EdgeGraph& graph, const std::vector<DijkstraSeed>& seeds,
                        const DijkstraOptions& options);

}  // namespace geodesia
