// The private extension geodesia._core: one bind_<family> call per algorithm family.
#include <nanobind/nanobind.h>

namespace nb = nanobind;

void bind_mesh(nb::module_& m);
void bind_graph(nb::module_& m);
void bind_intrinsic(nb::module_& m);
void bind_heat(nb::module_& m);
void bind_operators(nb::module_& m);
void bind_regularized(nb::module_& m);
void bind_fast_marching(nb::module_& m);
void bind_backtrace(nb::module_& m);
void bind_virtual_source(nb::module_& m);
void bind_exact(nb::module_& m);
void bind_grid(nb::module_& m);
void bind_trace(nb::module_& m);
void bind_flip(nb::module_& m);
void bind_linalg(nb::module_& m);

NB_MODULE(_core, m) {
  m.doc() = "geodesia's compiled core (private; use the geodesia package)";
  bind_mesh(m);
  bind_graph(m);
  bind_intrinsic(m);
  bind_heat(m);
  bind_operators(m);
  bind_regularized(m);
  bind_fast_marching(m);
  bind_backtrace(m);
  bind_virtual_source(m);
  bind_exact(m);
  bind_grid(m);
  bind_trace(m);
  bind_flip(m);
  bind_linalg(m);
}
