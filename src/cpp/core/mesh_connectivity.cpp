#include "mesh_connectivity.h"

#include <algorithm>
#include <numeric>
#include <limits>

#include "require.h"
#include "union_find.h"

namespace geodesia {
namespace {

// Fills a CSR structure from (row, value) pairs given row counts; values keep insertion order.
struct CsrBuilder {
  std::vector<index_t>& offsets;
  std::vector<index_t>& values;
  std::vector<index_t> cursor;

  CsrBuilder(std::vector<index_t>& off, std::vector<index_t>& val, const std::vector<index_t>& counts)
      : offsets(off), values(val) {
    offsets.assign(counts.size() + 1, 0);
    for (std::size_t i = 0; i < counts.size(); ++i) offsets[i + 1] = offsets[i] + counts[i];
    values.assign(static_cast<std::size_t>(offsets.back()), 0);
    cursor.assign(offsets.begin(), offsets.end() - 1);
  }
  std::size_t push(index_t row, index_t value) {
    std::size_t at = static_cast<std::size_t>(cursor[row]++);
    values[at] = value;
    return at;
  }
};

void build_edges(MeshConnectivity& c) {
  const std::size_t n_half = c.faces.size();
  // Key of each half-edge: (min, max) packed into 64 bits; sort (key, half-edge) records
  // directly (contiguous, no indirection), ties by half-edge id.
  struct Record {
    std::uint64_t key;
    index_t half_edge;
    bool operator<(const Record& o) const { return key != o.key ? key < o.key : half_edge < o.half_edge; }
  };
  std::vector<Record> records(n_half);
  for (std::size_t h = 0; h < n_half; ++h) {
    std::size_t f = h / 3, i = h % 3;
    auto a = static_cast<std::uint32_t>(c.faces[3 * f + i]);
    auto b = static_cast<std::uint32_t>(c.faces[3 * f + (i + 1) % 3]);
    if (a > b) std::swap(a, b);
    records[h] = {(static_cast<std::uint64_t>(a) << 32) | b, static_cast<index_t>(h)};
  }
  std::sort(records.begin(), records.end());
  auto key_at = [&](std::size_t k) { return records[k].key; };
  auto half_edge_at = [&](std::size_t k) { return records[k].half_edge; };

  c.face_edges.assign(n_half, 0);
  c.edges.clear();
  c.edge_face_offsets.assign(1, 0);
  c.edge_faces.clear();
  c.edges.reserve(n_half);  // exact for closed meshes; grows for meshes with boundary
  c.edge_faces.reserve(n_half);
  std::vector<std::pair<index_t, index_t>> by_opposite;  // (opposite vertex, face) on one edge
  for (std::size_t begin = 0; begin < n_half;) {
    std::size_t end = begin + 1;
    while (end < n_half && key_at(end) == key_at(begin)) ++end;
    const index_t e = static_cast<index_t>(c.edges.size() / 2);
    const std::uint64_t key = key_at(begin);
    c.edges.push_back(static_cast<index_t>(key >> 32));
    c.edges.push_back(static_cast<index_t>(key & 0xffffffffu));
    for (std::size_t j = begin; j < end; ++j) {
      c.face_edges[half_edge_at(j)] = e;
      c.edge_faces.push_back(half_edge_at(j) / 3);
    }
    c.edge_face_offsets.push_back(static_cast<index_t>(c.edge_faces.size()));
    const std::size_t run = end - begin;
    if (run == 1) {
      c.boundary_edges.push_back(e);
    } else if (run >= 3) {
      c.nonmanifold_edges.push_back(e);
    } else if (c.faces[half_edge_at(begin)] == c.faces[half_edge_at(begin + 1)]) {
      // Consistently oriented neighbours traverse their shared edge in opposite directions.
      c.inconsistent_edges.push_back(e);
    }
    if (run >= 2) {
      // Faces on one edge are duplicates when their third vertices agree: sort by it.
      by_opposite.clear();
      for (std::size_t j = begin; j < end; ++j) {
        const index_t h = half_edge_at(j);
        by_opposite.emplace_back(c.faces[3 * (h / 3) + (h % 3 + 2) % 3], h / 3);
      }
      std::sort(by_opposite.begin(), by_opposite.end());
      for (std::size_t j = 1; j < by_opposite.size(); ++j)
        if (by_opposite[j].first == by_opposite[j - 1].first) {
          c.duplicate_faces.push_back(by_opposite[j - 1].second);
          c.duplicate_faces.push_back(by_opposite[j].second);
        }
    }
    begin = end;
  }
  // Every duplicate pair was seen on each of its three edges: keep each pair once, sorted.
  std::vector<std::pair<index_t, index_t>> pairs;
  for (std::size_t k = 0; k < c.duplicate_faces.size(); k += 2)
    pairs.emplace_back(c.duplicate_faces[k], c.duplicate_faces[k + 1]);
  std::sort(pairs.begin(), pairs.end());
  pairs.erase(std::unique(pairs.begin(), pairs.end()), pairs.end());
  c.duplicate_faces.clear();
  for (const auto& [a, b] : pairs) {
    c.duplicate_faces.push_back(a);
    c.duplicate_faces.push_back(b);
  }
  c.edges.shrink_to_fit();
  // Edge-face lists are sorted by face id because half-edge ids grow with face id within a key.
}

void build_vertex_adjacency(MeshConnectivity& c) {
  std::vector<index_t> counts(c.n_vertices, 0);
  for (index_t v : c.faces) ++counts[v];
  {
    CsrBuilder csr(c.vertex_face_offsets, c.vertex_faces, counts);
    for (index_t f = 0; f < c.n_faces; ++f)
      for (int i = 0; i < 3; ++i) csr.push(c.faces[3 * f + i], f);
  }
  for (index_t v = 0; v < c.n_vertices; ++v)
    if (counts[v] == 0) c.unreferenced_vertices.push_back(v);

  std::fill(counts.begin(), counts.end(), 0);
  const index_t n_edges = c.n_edges();
  for (index_t e = 0; e < n_edges; ++e) {
    ++counts[c.edges[2 * e]];
    ++counts[c.edges[2 * e + 1]];
  }
  CsrBuilder csr(c.vertex_offsets, c.vertex_neighbors, counts);
  c.vertex_neighbor_edges.assign(c.vertex_neighbors.size(), 0);
  // Edges are sorted by (a, b), so every row receives its neighbours in increasing order.
  for (index_t e = 0; e < n_edges; ++e) {
    index_t a = c.edges[2 * e], b = c.edges[2 * e + 1];
    c.vertex_neighbor_edges[csr.push(a, b)] = e;
    c.vertex_neighbor_edges[csr.push(b, a)] = e;
  }
}

// A vertex is manifold when its corners form one fan: corners of faces sharing a two-face edge
// through the vertex are joined; more than one group means a bow-tie (or worse).
void find_nonmanifold_vertices(MeshConnectivity& c) {
  UnionFind<index_t> corners(c.faces.size());
  auto corner_of = [&](index_t face, index_t vertex) {
    for (int i = 0; i < 3; ++i)
      if (c.faces[3 * face + i] == vertex) return 3 * face + i;
    return index_t(-1);  // unreachable: the face contains the vertex
  };
  const index_t n_edges = c.n_edges();
  for (index_t e = 0; e < n_edges; ++e) {
    // Only two-face edges join fans: the endpoints of a non-manifold edge are non-manifold too.
    const index_t begin = c.edge_face_offsets[e];
    if (c.edge_face_offsets[e + 1] - begin != 2) continue;
    const index_t f0 = c.edge_faces[begin], f1 = c.edge_faces[begin + 1];
    for (int s = 0; s < 2; ++s) {
      const index_t v = c.edges[2 * e + s];
      corners.unite(corner_of(f0, v), corner_of(f1, v));
    }
  }
  std::vector<index_t> fans(c.n_vertices, 0);
  for (index_t k = 0; k < static_cast<index_t>(c.faces.size()); ++k)
    if (corners.find(k) == k) ++fans[c.faces[k]];
  for (index_t v = 0; v < c.n_vertices; ++v)
    if (fans[v] > 1) c.nonmanifold_vertices.push_back(v);
}

void build_components(MeshConnectivity& c) {
  UnionFind<index_t> sets(static_cast<std::size_t>(c.n_vertices));
  for (index_t f = 0; f < c.n_faces; ++f) {
    sets.unite(c.faces[3 * f], c.faces[3 * f + 1]);
    sets.unite(c.faces[3 * f], c.faces[3 * f + 2]);
  }
  std::vector<index_t> label_of_root(c.n_vertices, -1);
  c.vertex_component.assign(c.n_vertices, -1);
  c.n_components = 0;
  for (index_t v = 0; v < c.n_vertices; ++v) {
    if (c.vertex_face_offsets[v] == c.vertex_face_offsets[v + 1]) continue;  // unreferenced
    index_t r = sets.find(v);
    if (label_of_root[r] < 0) label_of_root[r] = c.n_components++;
    c.vertex_component[v] = label_of_root[r];
  }
  c.face_component.resize(c.n_faces);
  for (index_t f = 0; f < c.n_faces; ++f) c.face_component[f] = c.vertex_component[c.faces[3 * f]];
}

// Walks each connected component of the boundary-edge graph depth-first, emitting vertices in
// visiting order (for a simple loop this is the loop in order).
void build_boundary_loops(MeshConnectivity& c) {
  c.boundary_loop_offsets.assign(1, 0);
  c.boundary_loop_vertices.clear();
  if (c.boundary_edges.empty()) return;
  std::vector<index_t> counts(c.n_vertices, 0);
  for (index_t e : c.boundary_edges) {
    ++counts[c.edges[2 * e]];
    ++counts[c.edges[2 * e + 1]];
  }
  std::vector<index_t> offsets, incident;  // vertex -> boundary edges
  CsrBuilder csr(offsets, incident, counts);
  for (index_t e : c.boundary_edges) {
    csr.push(c.edges[2 * e], e);
    csr.push(c.edges[2 * e + 1], e);
  }
  std::vector<char> edge_used(c.n_edges(), 0), vertex_seen(c.n_vertices, 0);
  std::vector<index_t> stack;
  for (index_t start_edge : c.boundary_edges) {
    if (edge_used[start_edge]) continue;
    stack.assign(1, c.edges[2 * start_edge]);
    while (!stack.empty()) {
      index_t v = stack.back();
      if (!vertex_seen[v]) {
        vertex_seen[v] = 1;
        c.boundary_loop_vertices.push_back(v);
      }
      bool advanced = false;
      for (index_t k = offsets[v]; k < offsets[v + 1]; ++k) {
        index_t e = incident[k];
        if (edge_used[e]) continue;
        edge_used[e] = 1;
        index_t w = c.edges[2 * e] == v ? c.edges[2 * e + 1] : c.edges[2 * e];
        stack.push_back(w);
        advanced = true;
        break;
      }
      if (!advanced) stack.pop_back();
    }
    c.boundary_loop_offsets.push_back(static_cast<index_t>(c.boundary_loop_vertices.size()));
  }
}

}  // namespace

MeshConnectivity build_connectivity(const std::int64_t* faces, std::int64_t n_faces,
                                    std::int64_t n_vertices) {
  constexpr std::int64_t max_index = std::numeric_limits<index_t>::max() / 3;
  GEODESIA_REQUIRE(n_faces >= 0 && n_faces <= max_index, "n_faces=" << n_faces << " is out of range");
  GEODESIA_REQUIRE(n_vertices >= 0 && n_vertices <= max_index,
                   "n_vertices=" << n_vertices << " is out of range");
  GEODESIA_REQUIRE(n_faces == 0 || faces != nullptr, "faces is null");
  MeshConnectivity c;
  c.n_vertices = static_cast<index_t>(n_vertices);
  c.n_faces = static_cast<index_t>(n_faces);
  c.faces.resize(static_cast<std::size_t>(3 * n_faces));
  for (std::int64_t f = 0; f < n_faces; ++f) {
    for (int i = 0; i < 3; ++i) {
      std::int64_t v = faces[3 * f + i];
      GEODESIA_REQUIRE(v >= 0 && v < n_vertices, "faces[" << f << ", " << i << "]=" << v
                                                          << " is out of range for " << n_vertices
                                                          << " vertices");
      c.faces[3 * f + i] = static_cast<index_t>(v);
    }
    const index_t* t = &c.faces[3 * f];
    GEODESIA_REQUIRE(t[0] != t[1] && t[1] != t[2] && t[0] != t[2],
                     "face " << f << " repeats a vertex");
  }
  build_edges(c);
  build_vertex_adjacency(c);
  find_nonmanifold_vertices(c);
  build_components(c);
  build_boundary_loops(c);
  return c;
}

}  // namespace geodesia
