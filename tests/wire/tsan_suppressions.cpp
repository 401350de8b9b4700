// ThreadSanitizer reads these when a test is built with -fsanitize=thread (and ignores them
// otherwise). Cyclone DDS is not built with TSan: the lock-free atomics it synchronises with are
// invisible to TSan, which then reports races between two of Cyclone's own accesses (a free in
// dds_write's clean-up against a memcpy in dds_take, for instance). Races in rstar's code are still
// reported.

extern "C" const char* __tsan_default_suppressions();
extern "C" const char* __tsan_default_suppressions() {
  // The DDS Security plugins, which Cyclone loads with dlopen, are not built with TSan either.
  return "race:libddsc.so\n"
         "race:libdds_security_auth.so\n"
         "race:libdds_security_ac.so\n"
         "race:libdds_security_crypto.so\n";
}
