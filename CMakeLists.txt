cmake_minimum_required(VERSION 3.25)
project(uniplanner LANGUAGES CXX)

# ---------------------------------------------------------------------------------------------
# Build settings: C++20, Release (-O3) by default, -march=native unless turned off.
# ---------------------------------------------------------------------------------------------
set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG")
option(UNIPLANNER_NATIVE "Compile for this machine's CPU (-march=native)" ON)
if(UNIPLANNER_NATIVE)
  add_compile_options(-march=native)
endif()
add_compile_options(-Wall -Wextra -Wpedantic)
# GCC 12's own AVX-512 intrinsic headers trip -Wmaybe-uninitialized when Eigen inlines them
# (GCC bug 105593, fixed in GCC 13); the warning is in the compiler's headers, not ours.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  add_compile_options(-Wno-maybe-uninitialized)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(MPI REQUIRED COMPONENTS CXX)
find_package(spdlog REQUIRED)
find_package(CLI11 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(ZLIB REQUIRED)
find_package(OpenSSL REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(Threads REQUIRED)
find_package(GTest REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(BLOSC REQUIRED IMPORTED_TARGET blosc)
pkg_check_modules(ISAL REQUIRED IMPORTED_TARGET libisal)  # fast CRC-32 of pair/scene shards

# ---------------------------------------------------------------------------------------------
# One library per room (docs/architecture.md). Sources are globbed so that a new file needs no
# edit here; CONFIGURE_DEPENDS re-globs on every build.
# ---------------------------------------------------------------------------------------------
# A room with no sources yet is an INTERFACE library, so the link graph stays the same.
function(uniplanner_room target folder)
  file(GLOB_RECURSE sources CONFIGURE_DEPENDS ${folder}/*.cpp)
  if(sources)
    add_library(${target} STATIC ${sources})
    target_include_directories(${target} PUBLIC ${CMAKE_SOURCE_DIR})
    target_link_libraries(${target} PUBLIC ${ARGN})
  else()
    add_library(${target} INTERFACE)
    target_include_directories(${target} INTERFACE ${CMAKE_SOURCE_DIR})
    target_link_libraries(${target} INTERFACE ${ARGN})
  endif()
endfunction()

uniplanner_room(uniplanner_core core Eigen3::Eigen Threads::Threads)
uniplanner_room(uniplanner_storage storage uniplanner_core ZLIB::ZLIB PkgConfig::ISAL OpenSSL::Crypto
                nlohmann_json::nlohmann_json PkgConfig::BLOSC spdlog::spdlog)
# Waymo Scenario records: storage/importers/waymo_scenario.proto compiled by Debian's protoc.
find_package(Protobuf REQUIRED)
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/generated)
protobuf_generate(TARGET uniplanner_storage LANGUAGE cpp PROTOS storage/importers/waymo_scenario.proto
                  IMPORT_DIRS ${CMAKE_SOURCE_DIR} PROTOC_OUT_DIR ${CMAKE_BINARY_DIR}/generated)
target_include_directories(uniplanner_storage PUBLIC ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(uniplanner_storage PUBLIC protobuf::libprotobuf-lite)
uniplanner_room(uniplanner_dist dist uniplanner_core MPI::MPI_CXX spdlog::spdlog)
uniplanner_room(uniplanner_phases phases uniplanner_core uniplanner_storage uniplanner_dist
                yaml-cpp spdlog::spdlog)

# The CLI: launch/main.cpp plus one launch/command_*.cpp per subcommand. Each command file
# registers itself (launch/command_registry.h), so commands are compiled into the executable
# directly, never through a static library that could drop their registrars.
file(GLOB LAUNCH_SOURCES CONFIGURE_DEPENDS launch/*.cpp)
add_executable(uniplanner ${LAUNCH_SOURCES})
target_link_libraries(uniplanner PRIVATE uniplanner_phases CLI11::CLI11 yaml-cpp)
set_target_properties(uniplanner PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

enable_testing()
add_subdirectory(tests)
