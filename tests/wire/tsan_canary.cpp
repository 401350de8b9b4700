// A deliberate data race in rstar code that runs on Cyclone's receive thread: a reader's listener
// and the main thread both increment a plain int. The samples come from a child process (forked
// before any DDS entity exists), so that the listener runs on Cyclone's receive thread, not on
// the writer's thread as it does for a writer in the same process. Run by wire_tsan_canary_test
// in a TSan build, which requires ThreadSanitizer to report the race: the suppressions
// (tsan_suppressions.cpp) must not silence races in rstar's listener callbacks.
// Args: DOMAIN PARTITION.

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include "rstar/wire/endpoints.hpp"

namespace {

int g_unguarded = 0;  // written by both threads without synchronisation, on purpose

void bump() {
  g_unguarded = g_unguarded + 1;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace rstar::wire;
  if (argc != 3) return 2;
  const auto domain = static_cast<std::uint32_t>(std::stoul(argv[1]));
  EndpointOptions where;
  where.partitions = {argv[2]};
  const pid_t writer_pid = ::fork();
  if (writer_pid < 0) return 4;
  if (writer_pid == 0) {
    dds::Participant participant(domain);
    CancelWriter writer(participant, where);
    if (!writer.wait_for_readers(1, std::chrono::seconds(30))) ::_exit(3);
    for (std::uint64_t id = 1; id <= 50; ++id) {
      writer.write(CancelMsg{Guid{7}, id});
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    (void)writer.wait_for_acks(std::chrono::seconds(30));
    ::_exit(0);
  }
  dds::Participant participant(domain);
  CancelReader reader(participant, where);
  std::atomic<int> taken{0};
  reader.set_listener([&] {
    std::vector<Received<CancelMsg>> got;
    taken += static_cast<int>(reader.take(got));
    bump();  // on Cyclone's receive thread
  });
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (taken.load() < 50 && std::chrono::steady_clock::now() < until) {
    bump();  // on the main thread
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  reader.clear_listener();
  int status = 0;
  ::waitpid(writer_pid, &status, 0);
  std::printf("canary: %d samples, %d bumps\n", taken.load(), g_unguarded);
  return taken.load() == 50 ? 0 : 5;
}
