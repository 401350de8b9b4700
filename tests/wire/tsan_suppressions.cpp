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

// A race reported at an interceptor (free, memcpy, sendmsg, ...) has the interceptor, in libtsan,
// as its top frame and its caller below it: race_top cannot see that the caller is Cyclone. So
// interceptors called from a module not built with TSan do not record their memory accesses
// (ignore_noninstrumented_modules, TSan's own option for such modules); they still record the
// synchronisation they do (Cyclone's pthread mutexes), so rstar's accesses ordered by it are not
// reported. (called_from_lib: would drop that synchronisation too and report races that are not.)
extern "C" const char* __tsan_default_options();
extern "C" const char* __tsan_default_options() {
  return "ignore_noninstrumented_modules=1";
}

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
