# The load tool: the histogram and the Poisson schedule (units), its records files (round trip,
# exports, damage), and `rstar-client load` / `report` end to end against an in-process rstar
# server on real Cyclone DDS over loopback (CYCLONEDDS_URI is set by rstar_add_test); each DDS test
# uses its own domain id (220..226, 194..198) and a partition unique to its process.
rstar_add_test(load_units_test test_histogram.cpp test_schedule.cpp test_load_records.cpp
  LIBS rstar_cli rstar::load rstar::records nlohmann_json::nlohmann_json)
rstar_add_test(load_dds_test test_load_dds.cpp ../wire/tsan_suppressions.cpp
  LIBS rstar_cli rstar::load rstar::client rstar::server rstar::wire nlohmann_json::nlohmann_json
    Threads::Threads)
