# The wire layer: rstar.idl compiled once by idlc, the RAII layer over the Cyclone C API, the
# typed endpoints and the conversions. Server and client both link rstar::wire.

# Generates rstar.c / rstar.h into this binary folder. The generated C is compiled on its own,
# without the project's warning flags (written for our C++, not for generated C), and its objects
# go into rstar_wire: nothing else needs exporting.
idlc_generate(TARGET rstar_idl_c FILES rstar.idl)
add_library(rstar_idl_objects OBJECT ${CMAKE_CURRENT_BINARY_DIR}/rstar.c)
set_target_properties(rstar_idl_objects PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_link_libraries(rstar_idl_objects PRIVATE CycloneDDS::ddsc)
add_dependencies(rstar_idl_objects rstar_idl_c_generate)

add_library(rstar_wire
  src/allocator.cpp
  src/dds.cpp
  src/typed.cpp
  src/messages.cpp
  src/c_convert.cpp
  src/convert.cpp
  src/endpoints.cpp
  src/security.cpp
  $<TARGET_OBJECTS:rstar_idl_objects>)
add_library(rstar::wire ALIAS rstar_wire)
add_dependencies(rstar_wire rstar_idl_c_generate)  # our sources include the generated rstar.h
set_target_properties(rstar_wire PROPERTIES EXPORT_NAME wire OUTPUT_NAME rstar_wire)
target_include_directories(rstar_wire
  PUBLIC
    $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE
    ${CMAKE_CURRENT_SOURCE_DIR}/src
    ${CMAKE_CURRENT_BINARY_DIR})
target_compile_features(rstar_wire PUBLIC cxx_std_20)
# Public headers name no Cyclone type, so ddsc is a private dependency (for a static library CMake
# still puts it on the consumers' link line).
target_link_libraries(rstar_wire
  PUBLIC rstar::core
  PRIVATE CycloneDDS::ddsc rstar_build_flags)

# For the wire tests only: the private headers (typed.hpp, c_convert.hpp) and the generated C
# types. Not installed, not exported.
add_library(rstar_wire_internal INTERFACE)
target_include_directories(rstar_wire_internal INTERFACE
  ${CMAKE_CURRENT_SOURCE_DIR}/src
  ${CMAKE_CURRENT_BINARY_DIR})
target_link_libraries(rstar_wire_internal INTERFACE rstar_wire CycloneDDS::ddsc)
add_dependencies(rstar_wire_internal rstar_idl_c_generate)

install(TARGETS rstar_wire EXPORT rstarTargets ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(DIRECTORY include/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES cyclonedds-loopback.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/rstar)
