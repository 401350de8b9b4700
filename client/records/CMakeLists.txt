# rstar::records: the records files of the experiment and the load tool. The schema
# (../proto/rstar_records.proto) is compiled by Debian's protoc through CMake's FindProtobuf; the
# generated code is this library's public interface, so Protobuf stays out of every other
# library's headers (the tool's rstar_client_common, rstar_load and rstar_experiment link it
# privately).

find_package(Protobuf REQUIRED)

set(rstar_records_gen ${CMAKE_CURRENT_BINARY_DIR}/gen)
file(MAKE_DIRECTORY ${rstar_records_gen}/rstar/records)
protobuf_generate(
  LANGUAGE cpp
  PROTOS ${CMAKE_CURRENT_SOURCE_DIR}/../proto/rstar_records.proto
  APPEND_PATH
  PROTOC_OUT_DIR ${rstar_records_gen}/rstar/records
  OUT_VAR rstar_records_proto_sources)

# Generated code is compiled without the project's warnings (it is written for protoc's own
# style), but with its other flags (sanitizers, -march).
add_library(rstar_records_proto OBJECT ${rstar_records_proto_sources})
set_target_properties(rstar_records_proto PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(rstar_records_proto SYSTEM PUBLIC ${rstar_records_gen})
target_link_libraries(rstar_records_proto PUBLIC protobuf::libprotobuf PRIVATE rstar_build_flags)
target_compile_options(rstar_records_proto PRIVATE -w)

add_library(rstar_records STATIC src/records.cpp $<TARGET_OBJECTS:rstar_records_proto>)
add_library(rstar::records ALIAS rstar_records)
set_target_properties(rstar_records PROPERTIES EXPORT_NAME records OUTPUT_NAME rstar_records)
target_include_directories(rstar_records PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>)
# The generated header is included as "rstar/records/rstar_records.pb.h"; SYSTEM keeps our warnings
# out of protoc's code.
target_include_directories(rstar_records SYSTEM PUBLIC $<BUILD_INTERFACE:${rstar_records_gen}>)
target_compile_features(rstar_records PUBLIC cxx_std_20)
target_link_libraries(rstar_records PUBLIC protobuf::libprotobuf PRIVATE rstar_build_flags)
