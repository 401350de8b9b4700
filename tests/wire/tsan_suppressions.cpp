// ThreadSanitizer reads these when a test or binary is built with -fsanitize=thread (and ignores
// them otherwise). Only races whose *top* frame is inside Cyclone DDS are suppressed (race_top:):
// a plain race: pattern matches any frame of either stack, module names included, so it would
// also silence every race in rstar's own callbacks, which run on Cyclone's threads (the server's
// request listener, the client's reply listener). Those are reported, and fixed.
//
// Why Cyclone's own races are Cyclone's: libddsc is not built with TSan, so the lock-free atomics
// (ddsrt_atomic_*) and the futex-based conditions it synchronises with are invisible to TSan,
// which then reports a race between two accesses both made inside libddsc (a free in dds_write's
// clean-up against a read in dds_take's copy-out, a receive thread's write against a delivery
// thread's read of the same sample). The top frame is Cyclone's, so the access TSan blames is
// Cyclone's; an access by rstar to memory Cyclone touched has an rstar top frame and is reported.

extern "C" const char* __tsan_default_suppressions();
extern "C" const char* __tsan_default_suppressions() {
  // libddsc: its own accesses, synchronised by atomics TSan cannot see (above).
  // The DDS Security plugins, which Cyclone loads with dlopen, are not built with TSan either and
  // synchronise with libddsc's atomics the same way.
  return "race_top:libddsc.so\n"
         "race_top:libdds_security_auth.so\n"
         "race_top:libdds_security_ac.so\n"
         "race_top:libdds_security_crypto.so\n";
}
