#pragma once
// Conversions between the idlc-generated C samples and the messages of messages.hpp: the one
// place where a dds sequence becomes a std::vector. Private to the wire library and its tests.

#include "rstar.h"
#include "rstar/wire/messages.hpp"

namespace rstar::wire {

// ---- Messages to C samples (to write) -------------------------------------------------------
// The C sample borrows the message's buffers: its sequences point into the message's vectors
// with _release false, so it is valid while the message lives and unchanged, and it must never be
// passed to dds_sample_free. Strings are copied. Throws std::length_error for an id, a name or a
// sequence over its bound (a status message is cut instead).

void to_c(const PlanRequestMsg& msg, rstar_PlanRequest& out);
void to_c(const PlanReplyMsg& msg, rstar_PlanReply& out);
void to_c(const CancelMsg& msg, rstar_Cancel& out);
void to_c(const MapMsg& msg, rstar_Map& out);
void to_c(const ServerStatusMsg& msg, rstar_ServerStatus& out);

// ---- C samples to messages (as read) --------------------------------------------------------
// Never crash on a hostile sample: enums and booleans are read as raw integers, sequences whose
// length has no buffer or exceeds the bound are refused, strings are read up to their array's
// end. On a problem `out` still holds the ids (client and request id, or the key), so the
// server can answer. Only std::bad_alloc escapes. (Cyclone's serialiser already refuses such
// samples on write and read; these checks hold for any C sample, wherever it came from.)

Validation from_c(const rstar_PlanRequest& in, PlanRequestMsg& out);
Validation from_c(const rstar_PlanReply& in, PlanReplyMsg& out);
Validation from_c(const rstar_Cancel& in, CancelMsg& out);
Validation from_c(const rstar_Map& in, MapMsg& out);
Validation from_c(const rstar_ServerStatus& in, ServerStatusMsg& out);

}  // namespace rstar::wire
