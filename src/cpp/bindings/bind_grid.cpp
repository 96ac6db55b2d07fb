// Bindings for grid Fast Marching: convert, release the GIL, call; no logic.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/tuple.h>

#include <cmath>
#include <stdexcept>
#include <tuple>

#include "grid_anisotropic.h"
#include "grid_marching.h"
#include "grid_stencils.h"
#include "numpy_util.h"

namespace nb = nanobind;
using geodesia::bindings::Array;
using geodesia::bindings::to_numpy;


void bind_grid(nb::module_& m) {
  m.def(
      "grid_fast_marching",
      [](Array<std::int64_t, 1> shape, Array<double, 1> spacing, Array<double, 2> seeds, Array<std::int32_t, 1> labels,
         Array<double, 1> cost, Array<std::uint8_t, 1> mask, int order, double seed_radius, double max_distance,
         Array<std::int64_t, 1> targets, double heuristic, bool factored) {
        const std::size_t dim = shape.shape(0);
        if (dim < 2 || dim > 3 || spacing.shape(0) != dim) throw std::invalid_argument("shape and spacing must have 2 or 3 entries");
        if (seeds.shape(0) != labels.shape(0) || (seeds.shape(0) && seeds.shape(1) != dim))
          throw std::invalid_argument("seeds must be (k, dim) with k labels");
        if (std::isnan(max_distance) || !(seed_radius >= 0 && seed_radius <= 10)) throw std::invalid_argument("bad options");
        geodesia::GridOptions o;
        o.dim = static_cast<int>(dim);
        std::int64_t n = 1;
        for (std::size_t k = 0; k < dim; ++k) o.shape[k] = shape(k), o.spacing[k] = spacing(k), n *= std::max<std::int64_t>(shape(k), 0);
        if (cost.shape(0) != 0 && static_cast<std::int64_t>(cost.shape(0)) != n) throw std::invalid_argument("cost must have one value per node");
        if (mask.shape(0) != 0 && static_cast<std::int64_t>(mask.shape(0)) != n) throw std::invalid_argument("mask must have one value per node");
        o.cost = cost.shape(0) ? cost.data() : nullptr;
        o.mask = mask.shape(0) ? mask.data() : nullptr;
        o.order = order;
        o.seed_radius = seed_radius;
        o.max_distance = max_distance;
        o.targets.assign(targets.data(), targets.data() + targets.shape(0));
        if (!(heuristic >= 0 && heuristic <= 1)) throw std::invalid_argument("heuristic weight must be in [0, 1]");
        o.heuristic = heuristic > 0;
        o.heuristic_weight = heuristic;
        o.factored = factored;
        std::vector<geodesia::GridSeed> ss(seeds.shape(0));
        for (std::size_t i = 0; i < ss.size(); ++i) {
          for (std::size_t k = 0; k < 3; ++k) ss[i].position[k] = k < dim ? seeds(i, k) : 0.0;
          ss[i].label = labels(i);
        }
        geodesia::GridResult r;
        {
          nb::gil_scoped_release release;
          r = geodesia::grid_fast_marching(ss, o);
        }
        return std::make_tuple(to_numpy(std::move(r.distance)), to_numpy(std::move(r.label)), r.accepted,
                               r.second_order_fallbacks);
      },
      nb::arg("shape"), nb::arg("spacing"), nb::arg("seeds"), nb::arg("labels"), nb::arg("cost"), nb::arg("mask"),
      nb::arg("order"), nb::arg("seed_radius"), nb::arg("max_distance"), nb::arg("targets"), nb::arg("heuristic"),
      nb::arg("factored") = false);
  m.def(
      "anisotropic_grid_fast_marching",
      [](Array<std::int64_t, 1> shape, Array<double, 1> spacing, Array<double, 2> seeds, Array<std::int32_t, 1> labels,
         Array<double, 1> metric, Array<std::uint8_t, 1> mask, double seed_radius, double max_distance,
         Array<std::int64_t, 1> targets, bool rings, int ring_offset_bound) {
        const std::size_t dim = shape.shape(0);
        if ((dim != 2 && dim != 3) || spacing.shape(0) != dim) throw std::invalid_argument("anisotropic marching is 2D or 3D");
        if (seeds.shape(0) != labels.shape(0) || (seeds.shape(0) && seeds.shape(1) != dim))
          throw std::invalid_argument("seeds must be (k, d) with k labels");
        if (std::isnan(max_distance) || !(seed_radius >= 0 && seed_radius <= 10)) throw std::invalid_argument("bad options");
        geodesia::AnisotropicGridOptions o;
        o.dim = static_cast<int>(dim);
        std::int64_t n = 1;
        for (std::size_t a = 0; a < dim; ++a) {
          o.shape[a] = shape(a), o.spacing[a] = spacing(a);
          if (o.shape[a] < 1 || o.shape[a] >= (std::int64_t(1) << 31)) throw std::invalid_argument("grid shape is invalid");
          n *= o.shape[a];
          if (n >= (std::int64_t(1) << 31)) throw std::invalid_argument("grid shape is invalid");
        }
        const std::int64_t dd = static_cast<std::int64_t>(dim * dim);
        if (static_cast<std::int64_t>(metric.shape(0)) == dd) o.constant_metric = true;
        else if (static_cast<std::int64_t>(metric.shape(0)) != dd * n) throw std::invalid_argument("metric must be (d, d) or one (d, d) per node");
        o.metric = metric.data();
        if (mask.shape(0) != 0 && static_cast<std::int64_t>(mask.shape(0)) != n) throw std::invalid_argument("mask must have one value per node");
        o.mask = mask.shape(0) ? mask.data() : nullptr;
        o.seed_radius = seed_radius, o.max_distance = max_distance;
        o.targets.assign(targets.data(), targets.data() + targets.shape(0));
        o.rings = rings, o.ring_offset_bound = std::max(0, ring_offset_bound);
        std::vector<geodesia::GridSeedPoint> ss(seeds.shape(0));
        for (std::size_t i = 0; i < ss.size(); ++i) {
          ss[i] = {{0, 0, 0}, labels(i)};
          for (std::size_t a = 0; a < dim; ++a) ss[i].position[a] = seeds(i, a);
        }
        geodesia::AnisotropicGridResult r;
        {
          nb::gil_scoped_release release;
          r = geodesia::anisotropic_grid_fast_marching(ss, o);
        }
        return std::make_tuple(to_numpy(std::move(r.distance)), to_numpy(std::move(r.label)), r.accepted, r.max_offset,
                               r.in_rings);
      },
      nb::arg("shape"), nb::arg("spacing"), nb::arg("seeds"), nb::arg("labels"), nb::arg("metric"), nb::arg("mask"),
      nb::arg("seed_radius"), nb::arg("max_distance"), nb::arg("targets"), nb::arg("rings") = true,
      nb::arg("ring_offset_bound") = 0,
      "(distance, label, accepted, max_offset, in_rings). rings=False builds every stencil before the march "
      "(the same answers); ring_offset_bound > 0 replaces the rings' offset bound (tests: forces the fallback).");
  m.def("first_bad_tensor", [](Array<double, 1> H, int dim) {
    if ((dim != 2 && dim != 3) || H.shape(0) % (dim * dim) != 0)
      throw std::invalid_argument("H must hold whole 2×2 or 3×3 tensors");
    const double* data = H.data();
    const auto n = static_cast<std::int64_t>(H.shape(0) / (dim * dim));
    geodesia::BadTensor bad;
    {
      nb::gil_scoped_release release;
      bad = geodesia::first_bad_tensor(data, n, dim);
    }
    return std::make_tuple(bad.kind, bad.node);
  }, nb::arg("H"), nb::arg("dim"), "(kind, node) of the first bad tensor: 1 non-finite or asymmetric, 2 not SPD, 0 none.");
  m.def("selling", [](Array<double, 2> D) {
    const std::size_t dim = D.shape(0);
    if ((dim != 2 && dim != 3) || D.shape(1) != dim) throw std::invalid_argument("D must be 2×2 or 3×3");
    double flat[9], rho[6];
    int e[6][3];
    for (std::size_t i = 0; i < dim; ++i)
      for (std::size_t j = 0; j < dim; ++j) flat[dim * i + j] = D(i, j);
    const int k = geodesia::selling(static_cast<int>(dim), flat, rho, e);
    std::vector<double> w(rho, rho + k);
    std::vector<std::int64_t> off;
    for (int t = 0; t < k; ++t)
      for (std::size_t a = 0; a < dim; ++a) off.push_back(e[t][a]);
    return std::make_tuple(to_numpy(std::move(w)), to_numpy(std::move(off), {static_cast<std::size_t>(k), dim}));
  }, nb::arg("D"));
}
