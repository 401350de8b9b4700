# The experiment command: records files, plan expansion, the --quick run end to end, and resume
# after an interruption, a torn record and a real SIGKILL (of the rstar-client executable).
rstar_add_test(rstar_experiment_tests
  test_records.cpp
  test_plan.cpp
  test_experiment.cpp
  test_fit.cpp
  ../wire/tsan_suppressions.cpp
  LIBS rstar_cli rstar::experiment rstar::records spdlog::spdlog Threads::Threads)
add_dependencies(rstar_experiment_tests rstar-client rstar-server)
target_compile_definitions(rstar_experiment_tests PRIVATE
  RSTAR_CLIENT_EXE="$<TARGET_FILE:rstar-client>"
  RSTAR_SERVER_BINARY="$<TARGET_FILE:rstar-server>")

# --remote against the real rstar-server binary (domain 227, a partition per process). HEAVY:
# each test runs dozens of grids through a server process for up to ten seconds, two processes
# busy on the two cores, and one kills a server mid-run and waits for its loss to show.
rstar_add_test(rstar_experiment_remote_test
  test_remote.cpp
  ../wire/tsan_suppressions.cpp
  HEAVY
  LIBS rstar_cli rstar::experiment rstar::records spdlog::spdlog Threads::Threads)
add_dependencies(rstar_experiment_remote_test rstar-client rstar-server)
target_compile_definitions(rstar_experiment_remote_test PRIVATE
  RSTAR_CLIENT_EXE="$<TARGET_FILE:rstar-client>"
  RSTAR_SERVER_BINARY="$<TARGET_FILE:rstar-server>")
