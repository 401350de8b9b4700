#include "cli/record_convert.hpp"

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

}  // namespace rstar::cli
