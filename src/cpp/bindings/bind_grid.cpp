// Bindings for grid Fast Marching: convert, release the GIL, call; no logic.
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/tuple.h>

#include <cmath>
#include <stdexcept>
#include <tuple>

#include "grid_anisotropic.h"
#include "grid_marching.h"
#include "numpy_util.h"

namespace nb = nanobind;
using geodesia::bindings::Array;
using geodesia::bindings::to_numpy;


void bind_grid(nb::module_& m) {
  m.def(
      "grid_fast_marching",
      [](Array<std::int64_t, 1> shape, Array<double, 1> spacing, Array<double, 2> seeds, Array<std::int32_t, 1> labels,
         Array<double, 1> cost, Array<std::uint8_t, 1> mask, int order, double seed_radius, double max_distance,
         Array<std::int64_t, 1> targets, double heuristic) {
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
      nb::arg("order"), nb::arg("seed_radius"), nb::arg("max_distance"), nb::arg("targets"), nb::arg("heuristic"));
  m.def(
      "anisotropic_grid_fast_marching",
      [](Array<std::int64_t, 1> shape, Array<double, 1> spacing, Array<double, 2> seeds, Array<std::int32_t, 1> labels,
         Array<double, 1> metric, Array<std::uint8_t, 1> mask, double seed_radius, double max_distance,
         Array<std::int64_t, 1> targets) {
        if (shape.shape(0) != 2 || spacing.shape(0) != 2) throw std::invalid_argument("anisotropic marching is 2D");
        if (seeds.shape(0) != labels.shape(0) || (seeds.shape(0) && seeds.shape(1) != 2))
          throw std::invalid_argument("seeds must be (k, 2) with k labels");
        if (std::isnan(max_distance) || !(seed_radius >= 0 && seed_radius <= 10)) throw std::invalid_argument("bad options");
        geodesia::AnisotropicGridOptions o;
        o.shape[0] = shape(0), o.shape[1] = shape(1), o.spacing[0] = spacing(0), o.spacing[1] = spacing(1);
        if (o.shape[0] < 1 || o.shape[1] < 1) throw std::invalid_argument("grid shape is invalid");
        const std::int64_t n = o.shape[0] * o.shape[1];
        if (metric.shape(0) == 4) o.constant_metric = true;
        else if (static_cast<std::int64_t>(metric.shape(0)) != 4 * n) throw std::invalid_argument("metric must be (2, 2) or one (2, 2) per node");
        o.metric = metric.data();
        if (mask.shape(0) != 0 && static_cast<std::int64_t>(mask.shape(0)) != n) throw std::invalid_argument("mask must have one value per node");
        o.mask = mask.shape(0) ? mask.data() : nullptr;
        o.seed_radius = seed_radius, o.max_distance = max_distance;
        o.targets.assign(targets.data(), targets.data() + targets.shape(0));
        std::vector<geodesia::GridSeedPoint> ss(seeds.shape(0));
        for (std::size_t i = 0; i < ss.size(); ++i) ss[i] = {{seeds(i, 0), seeds(i, 1)}, labels(i)};
        geodesia::AnisotropicGridResult r;
        {
          nb::gil_scoped_release release;
          r = geodesia::anisotropic_grid_fast_marching(ss, o);
        }
        return std::make_tuple(to_numpy(std::move(r.distance)), to_numpy(std::move(r.label)), r.accepted, r.max_offset);
      },
      nb::arg("shape"), nb::arg("spacing"), nb::arg("seeds"), nb::arg("labels"), nb::arg("metric"), nb::arg("mask"),
      nb::arg("seed_radius"), nb::arg("max_distance"), nb::arg("targets"));
  m.def("selling_2d", [](double d00, double d01, double d11) {
    double rho[3];
    int e[3][2];
    geodesia::selling_2d(d00, d01, d11, rho, e);
    std::vector<double> w(rho, rho + 3);
    std::vector<std::int64_t> off{e[0][0], e[0][1], e[1][0], e[1][1], e[2][0], e[2][1]};
    return std::make_tuple(to_numpy(std::move(w)), to_numpy(std::move(off), {3, 2}));
  });
}
