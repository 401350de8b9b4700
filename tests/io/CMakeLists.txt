rstar_add_test(map_io_test map_io_test.cpp LIBS GTest::gmock)
rstar_add_test(testbed_test testbed_test.cpp LIBS GTest::gmock)
