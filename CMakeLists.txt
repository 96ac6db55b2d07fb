cmake_minimum_required(VERSION 3.18)
project(geodesia LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# Pure C++ core: no Python headers. Explicit source list.
add_library(geodesia_core STATIC
  src/cpp/core/mesh_connectivity.cpp
  src/cpp/core/graph_distance.cpp
  src/cpp/core/intrinsic_triangulation.cpp
  src/cpp/core/heat_method.cpp
  src/cpp/core/cotan_laplacian.cpp
  src/cpp/core/fast_marching.cpp
  src/cpp/core/backtrace.cpp
  src/cpp/core/virtual_source.cpp
  src/cpp/core/exact_geodesics.cpp
  src/cpp/core/sweep_partition.cpp
  src/cpp/core/grid_marching.cpp
  src/cpp/core/grid_anisotropic.cpp
  src/cpp/core/grid_stencils.cpp
  src/cpp/core/trace_geodesic.cpp
  src/cpp/core/exact_path.cpp
  src/cpp/core/signpost_triangulation.cpp
  src/cpp/core/flip_geodesics.cpp
  src/cpp/core/path_correction.cpp
  src/cpp/core/regularized_step.cpp
  src/cpp/core/supernodal_solve.cpp
)
target_include_directories(geodesia_core PUBLIC src/cpp/core)
if(MSVC)
  target_compile_options(geodesia_core PRIVATE /W4)
else()
  # -fno-math-errno: sqrt compiles to one instruction (no errno branch and library call); the
  # core never reads errno.
  target_compile_options(geodesia_core PRIVATE -Wall -Wextra -O3 -fno-math-errno)
endif()

find_package(Python 3.9 COMPONENTS Interpreter Development.Module REQUIRED)
execute_process(
  COMMAND "${Python_EXECUTABLE}" -m nanobind --cmake_dir
  OUTPUT_STRIP_TRAILING_WHITESPACE OUTPUT_VARIABLE nanobind_ROOT)
find_package(nanobind CONFIG REQUIRED)

nanobind_add_module(_core NB_STATIC
  src/cpp/bindings/module.cpp
  src/cpp/bindings/bind_mesh.cpp
  src/cpp/bindings/bind_graph.cpp
  src/cpp/bindings/bind_intrinsic.cpp
  src/cpp/bindings/bind_heat.cpp
  src/cpp/bindings/bind_operators.cpp
  src/cpp/bindings/bind_fast_marching.cpp
  src/cpp/bindings/bind_backtrace.cpp
  src/cpp/bindings/bind_virtual_source.cpp
  src/cpp/bindings/bind_exact.cpp
  src/cpp/bindings/bind_grid.cpp
  src/cpp/bindings/bind_trace.cpp
  src/cpp/bindings/bind_flip.cpp
  src/cpp/bindings/bind_regularized.cpp
  src/cpp/bindings/bind_linalg.cpp
)
target_link_libraries(_core PRIVATE geodesia_core)
install(TARGETS _core LIBRARY DESTINATION geodesia)
