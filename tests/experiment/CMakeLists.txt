# The experiment command: records files, plan expansion, the --quick run end to end, and resume
# after an interruption, a torn record and a real SIGKILL (of the rstar-client executable); then
# --remote against the real rstar-server binary (domain 227, a partition per process).
rstar_add_test(rstar_experiment_tests
  test_records.cpp
  test_plan.cpp
  test_experiment.cpp
  test_fit.cpp
  test_remote.cpp
  ../wire/tsan_suppressions.cpp
  LIBS rstar_cli rstar::experiment rstar::records spdlog::spdlog Threads::Threads)
add_dependencies(rstar_experiment_tests rstar-client rstar-server)
target_compile_definitions(rstar_experiment_tests PRIVATE
  RSTAR_CLIENT_EXE="$<TARGET_FILE:rstar-client>"
  RSTAR_SERVER_BINARY="$<TARGET_FILE:rstar-server>")
