#pragma once
// What the server does with a PlanRequest once a sample has been read, as one function the two
// request fuzz targets share, with the invariants that must hold at every step.

#include "rstar.h"
#include "rstar/wire/convert.hpp"
#include "rstar/wire/messages.hpp"

namespace rstar::fuzz {

/// from_c on a C sample (as the reader hands it over), then, when it is accepted, check_request.
/// Invariants: a refusal names its code and why; an accepted sample converts back (to_c) and
/// again (from_c) to the same message.
void check_sample(const rstar_PlanRequest& sample, const wire::Limits& limits);

/// to_job as the server calls it (map references resolve to one small stored map, "stored"
/// version 1), then the invariants: the outcome agrees with an independent check of the
/// message's structure; an accepted request has start and goal free and in bounds of a grid of
/// the stated size, whose cells follow the occupancy values; and a small accepted grid plans,
/// with a bounded budget, to ok with a valid path, to no_path only when start and goal are not
/// connected, or to a timeout.
void check_request(const wire::PlanRequestMsg& msg, const wire::Limits& limits);

}  // namespace rstar::fuzz
