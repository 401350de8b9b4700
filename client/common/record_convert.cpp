#include "common/record_convert.hpp"

#include <cmath>

#include "rstar/records/records.hpp"

namespace rstar::cli {

void fill_telemetry(records::Telemetry& out, const core::Telemetry& t,
                    const core::CostModel& costs) {
  out.set_cells(t.cells);
  out.set_expansions(t.expansions);
  out.set_local_searches(t.local_searches);
  out.set_avoid_labels(t.avoid_labels);
  out.set_local_expansions(t.local_expansions);
  out.set_local_peak_cells(t.local_peak_cells);
  out.set_time_us(t.time_us);
  out.set_cost(t.cost);
  out.set_length(t.length);
  out.set_weight(t.weight);
  out.set_k(t.rstar.k);
  out.set_delta(costs.to_units(t.rstar.delta));
  out.set_radius_cells(t.rstar.radius_cells);
  out.set_m(t.rstar.m);
  out.set_seed(t.seed);
}

core::Telemetry read_telemetry(const records::Telemetry& in, const core::CostModel& costs) {
  core::Telemetry t;
  t.cells = in.cells();
  t.expansions = in.expansions();
  t.local_searches = in.local_searches();
  t.avoid_labels = in.avoid_labels();
  t.local_expansions = in.local_expansions();
  t.local_peak_cells = in.local_peak_cells();
  t.time_us = in.time_us();
  t.cost = in.cost();
  t.length = in.length();
  t.weight = in.weight();
  t.rstar.k = in.k();
  t.rstar.delta =
      static_cast<core::Cost>(std::llround(in.delta() * static_cast<double>(costs.scale)));
  t.rstar.radius_cells = in.radius_cells();
  t.rstar.m = in.m();
  t.seed = in.seed();
  return t;
}

}  // namespace rstar::cli
