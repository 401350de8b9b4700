# ctest driver: installs the build into a fresh prefix, then configures, builds and runs the
# consumer project against it. Run with cmake -P and
#   -DBUILD_DIR=<rstar build> -DCONSUMER_DIR=<this folder> -DWORK_DIR=<scratch folder>
#   -DGENERATOR=<generator> -DCXX_COMPILER=<compiler> -DDOMAIN=<DDS domain>
foreach(var BUILD_DIR CONSUMER_DIR WORK_DIR GENERATOR CXX_COMPILER DOMAIN)
  if(NOT DEFINED ${var})
    message(FATAL_ERROR "check_consumer.cmake: -D${var}=... is required")
  endif()
endforeach()

# run_step(WHAT [SHOW] COMMAND...): runs the command, stops with its output if it fails; SHOW
# prints the output of a successful run too.
function(run_step what)
  set(show FALSE)
  set(command ${ARGN})
  if(ARGV1 STREQUAL "SHOW")
    set(show TRUE)
    list(POP_FRONT command)
  endif()
  execute_process(COMMAND ${command} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE out)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${what} failed (${rc}):\n${out}")
  endif()
  if(show)
    message(STATUS "${what}: ok\n${out}")
  else()
    message(STATUS "${what}: ok")
  endif()
endfunction()

file(REMOVE_RECURSE "${WORK_DIR}")
set(prefix "${WORK_DIR}/prefix")
run_step("install into ${prefix}" ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}")
run_step("configure the consumer"
  ${CMAKE_COMMAND} -S "${CONSUMER_DIR}" -B "${WORK_DIR}/build" -G "${GENERATOR}"
    -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER=${CXX_COMPILER}
    -DCMAKE_PREFIX_PATH=${prefix} -DCMAKE_FIND_USE_PACKAGE_REGISTRY=OFF)
run_step("build the consumer" ${CMAKE_COMMAND} --build "${WORK_DIR}/build")
# A TSan build's libraries bring the TSan runtime; Cyclone itself is not built with it.
file(WRITE "${WORK_DIR}/tsan.supp" "race:libddsc.so\n")
run_step("run the consumer" SHOW
  ${CMAKE_COMMAND} -E env "TSAN_OPTIONS=suppressions=${WORK_DIR}/tsan.supp"
    "${WORK_DIR}/build/rstar_consumer" ${DOMAIN})
