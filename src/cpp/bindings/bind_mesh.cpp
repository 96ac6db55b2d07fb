// Bindings for mesh connectivity: convert, release the GIL, call; no logic.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>

#include "mesh_connectivity.h"
#include "numpy_util.h"

namespace nb = nanobind;
using geodesia::MeshConnectivity;
using geodesia::bindings::view;

using FacesArray = nb::ndarray<const std::int64_t, nb::ndim<2>, nb::c_contig, nb::device::cpu>;

void bind_mesh(nb::module_& m) {
  auto ref = nb::rv_policy::reference_internal;
  nb::class_<MeshConnectivity>(m, "MeshConnectivity")
      .def("__init__",
           [](MeshConnectivity* self, FacesArray faces, std::int64_t n_vertices) {
             if (faces.shape(1) != 3) throw std::invalid_argument("faces must have shape (m, 3)");
             const std::int64_t* data = faces.data();
             const auto n_faces = static_cast<std::int64_t>(faces.shape(0));
             MeshConnectivity built;
             {
               nb::gil_scoped_release release;
               built = geodesia::build_connectivity(data, n_faces, n_vertices);
             }
             new (self) MeshConnectivity(std::move(built));
           },
           nb::arg("faces"), nb::arg("n_vertices"))
      .def_prop_ro("n_vertices", [](const MeshConnectivity& c) { return c.n_vertices; })
      .def_prop_ro("n_faces", [](const MeshConnectivity& c) { return c.n_faces; })
      .def_prop_ro("n_edges", [](const MeshConnectivity& c) { return c.n_edges(); })
      .def_prop_ro("n_components", [](const MeshConnectivity& c) { return c.n_components; })
      .def_prop_ro("edges", [](const MeshConnectivity& c) { return view(c.edges, 2); }, ref)
      .def_prop_ro("face_edges", [](const MeshConnectivity& c) { return view(c.face_edges, 3); }, ref)
      .def_prop_ro("edge_face_offsets", [](const MeshConnectivity& c) { return view(c.edge_face_offsets); }, ref)
      .def_prop_ro("edge_faces", [](const MeshConnectivity& c) { return view(c.edge_faces); }, ref)
      .def_prop_ro("vertex_face_offsets", [](const MeshConnectivity& c) { return view(c.vertex_face_offsets); }, ref)
      .def_prop_ro("vertex_faces", [](const MeshConnectivity& c) { return view(c.vertex_faces); }, ref)
      .def_prop_ro("vertex_offsets", [](const MeshConnectivity& c) { return view(c.vertex_offsets); }, ref)
      .def_prop_ro("vertex_neighbors", [](const MeshConnectivity& c) { return view(c.vertex_neighbors); }, ref)
      .def_prop_ro("vertex_neighbor_edges", [](const MeshConnectivity& c) { return view(c.vertex_neighbor_edges); }, ref)
      .def_prop_ro("boundary_edges", [](const MeshConnectivity& c) { return view(c.boundary_edges); }, ref)
      .def_prop_ro("nonmanifold_edges", [](const MeshConnectivity& c) { return view(c.nonmanifold_edges); }, ref)
      .def_prop_ro("nonmanifold_vertices", [](const MeshConnectivity& c) { return view(c.nonmanifold_vertices); }, ref)
      .def_prop_ro("inconsistent_edges", [](const MeshConnectivity& c) { return view(c.inconsistent_edges); }, ref)
      .def_prop_ro("unreferenced_vertices", [](const MeshConnectivity& c) { return view(c.unreferenced_vertices); }, ref)
      .def_prop_ro("duplicate_faces", [](const MeshConnectivity& c) { return view(c.duplicate_faces, 2); }, ref)
      .def_prop_ro("boundary_loop_offsets", [](const MeshConnectivity& c) { return view(c.boundary_loop_offsets); }, ref)
      .def_prop_ro("boundary_loop_vertices", [](const MeshConnectivity& c) { return view(c.boundary_loop_vertices); }, ref)
      .def_prop_ro("vertex_component", [](const MeshConnectivity& c) { return view(c.vertex_component); }, ref)
      .def_prop_ro("face_component", [](const MeshConnectivity& c) { return view(c.face_component); }, ref);
}
