#pragma once
// The one place a core result becomes the records' Protobuf form, shared by the experiment and the
// load tool so that both write the same fields the same way. The Protobuf type is only declared
// here: no header under client/cli, common, load or experiment includes a Protobuf header.

#include "rstar/core/cost_model.hpp"
#include "rstar/core/planner.hpp"

namespace rstar::records {
class Telemetry;
}  // namespace rstar::records

namespace rstar::cli {

/// Fills `out` from the core's telemetry; Δ is stored in the cost units of `costs`.
void fill_telemetry(records::Telemetry& out, const core::Telemetry& t,
                    const core::CostModel& costs);

/// The reverse of fill_telemetry (Δ back from the cost units of `costs`).
core::Telemetry read_telemetry(const records::Telemetry& in, const core::CostModel& costs);

}  // namespace rstar::cli
