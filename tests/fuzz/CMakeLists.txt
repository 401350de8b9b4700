# libFuzzer targets for every parser of hostile input. With RSTAR_FUZZ=ON (clang) each target links
# libFuzzer (-fsanitize=fuzzer) over libraries instrumented with -fsanitize=fuzzer-no-link plus
# ASan and UBSan, and docker/dev.sh fuzz runs them. In every other build the same targets link
# replay_main.cpp instead and run once over their corpus (tests/fuzz/corpus/<target>/) as a ctest,
# so the reproducers of fixed crashes stay checked by GCC's release and sanitizer builds too.

set(RSTAR_FUZZ_CORPUS ${CMAKE_CURRENT_SOURCE_DIR}/corpus)

# Shared by the two request targets: from_c, to_job and bounded planning, with their invariants.
add_library(rstar_fuzz_request STATIC request_check.cpp)
target_include_directories(rstar_fuzz_request PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(rstar_fuzz_request PUBLIC rstar_wire_internal PRIVATE rstar_build_flags)

if(NOT RSTAR_FUZZ)
  add_library(rstar_fuzz_replay STATIC replay_main.cpp)
  target_link_libraries(rstar_fuzz_replay PRIVATE rstar_build_flags)
endif()

set(RSTAR_FUZZ_TARGETS "")
# rstar_add_fuzzer(NAME SOURCE LIBS...)
function(rstar_add_fuzzer name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE rstar_build_flags ${ARGN})
  if(RSTAR_FUZZ)
    target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  else()
    target_link_libraries(${name} PRIVATE rstar_fuzz_replay)
    add_test(NAME ${name}_corpus COMMAND ${name} ${RSTAR_FUZZ_CORPUS}/${name})
  endif()
  set(RSTAR_FUZZ_TARGETS ${RSTAR_FUZZ_TARGETS} ${name} PARENT_SCOPE)
endfunction()

rstar_add_fuzzer(fuzz_movingai_map fuzz_movingai_map.cpp rstar::core)
rstar_add_fuzzer(fuzz_movingai_scen fuzz_movingai_scen.cpp rstar::core)
rstar_add_fuzzer(fuzz_ros_map fuzz_ros_map.cpp rstar::core)
rstar_add_fuzzer(fuzz_records fuzz_records.cpp rstar::records)
rstar_add_fuzzer(fuzz_plan_request fuzz_plan_request.cpp rstar_fuzz_request)
rstar_add_fuzzer(fuzz_plan_request_cdr fuzz_plan_request_cdr.cpp rstar_fuzz_request)

# The list docker/dev.sh fuzz runs, one target per line.
string(REPLACE ";" "\n" rstar_fuzz_list "${RSTAR_FUZZ_TARGETS}")
file(GENERATE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/fuzz_targets.txt CONTENT "${rstar_fuzz_list}\n")

# Writes the generated seeds (requests serialised by Cyclone, records files by RecordWriter); run
# by hand when the IDL, the records schema or the structured format changes:
#   fuzz_make_seeds tests/fuzz/corpus
add_executable(fuzz_make_seeds make_seeds.cpp)
target_link_libraries(fuzz_make_seeds PRIVATE rstar_build_flags rstar_wire_internal rstar::records)
