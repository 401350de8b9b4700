# A project outside rstar that uses the installed package, as any consumer would:
#   cmake -S tests/consumer -B build -DCMAKE_PREFIX_PATH=<rstar's install prefix>
cmake_minimum_required(VERSION 3.25)
project(rstar_consumer LANGUAGES CXX)

find_package(rstar 0.1 CONFIG REQUIRED)

add_executable(rstar_consumer main.cpp)
target_link_libraries(rstar_consumer PRIVATE rstar::client)
