# Test registration by folder: the folder is the ctest label (unit, gradcheck, parity, mpi, slow).
# Below each label folder the tests mirror the source tree (tests/unit/core/nn/layers_test.cpp tests
# core/nn/); a test's name is <label>_<file name>, so file names are unique within a label.
#   tests/<label>/.../<name>_test.cpp  -> one gtest executable, every TEST registered with the label;
#                                     under tests/mpi/ the whole executable runs under mpirun -np 2.
#   tests/<label>/.../<name>_test.sh   -> a bash script test; it gets UNIPLANNER_BIN, UNIPLANNER_SOURCE_DIR
#                                     and UNIPLANNER_BUILD_DIR in its environment; exit 77 reports it skipped.
include(GoogleTest)

file(GLOB TESTING_SOURCES CONFIGURE_DEPENDS common/*.cpp)
add_library(uniplanner_testing STATIC ${TESTING_SOURCES})
target_link_libraries(uniplanner_testing PUBLIC uniplanner_phases GTest::gtest)
target_compile_definitions(uniplanner_testing PUBLIC
  UNIPLANNER_SOURCE_DIR="${CMAKE_SOURCE_DIR}" UNIPLANNER_BUILD_DIR="${CMAKE_BINARY_DIR}")

set(MPIRUN_FLAGS -np 2 --oversubscribe --allow-run-as-root --bind-to none)
set(SCRIPT_ENV "UNIPLANNER_BIN=${CMAKE_BINARY_DIR}/uniplanner;UNIPLANNER_SOURCE_DIR=${CMAKE_SOURCE_DIR};UNIPLANNER_BUILD_DIR=${CMAKE_BINARY_DIR};OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1")

foreach(label unit gradcheck parity mpi slow)
  file(GLOB_RECURSE test_sources CONFIGURE_DEPENDS ${label}/*_test.cpp)
  foreach(source ${test_sources})
    get_filename_component(name ${source} NAME_WE)
    set(target ${label}_${name})
    add_executable(${target} ${source})
    target_link_libraries(${target} PRIVATE uniplanner_testing GTest::gtest_main)
    # launch/ is compiled into the executable, not a library: tests/<label>/launch/X_test.cpp
    # builds launch/X.cpp itself, when there is one.
    string(REGEX REPLACE "_test$" "" tested ${name})
    if(source MATCHES "/launch/[^/]*_test.cpp$" AND EXISTS ${CMAKE_SOURCE_DIR}/launch/${tested}.cpp)
      target_sources(${target} PRIVATE ${CMAKE_SOURCE_DIR}/launch/${tested}.cpp)
    endif()
    if(label STREQUAL "mpi")
      add_test(NAME ${target} COMMAND ${MPIEXEC_EXECUTABLE} ${MPIRUN_FLAGS} $<TARGET_FILE:${target}>)
      set_tests_properties(${target} PROPERTIES LABELS mpi TIMEOUT 300 ENVIRONMENT "${SCRIPT_ENV}")
    else()
      gtest_discover_tests(${target} PROPERTIES LABELS ${label} ENVIRONMENT "${SCRIPT_ENV}"
                           DISCOVERY_TIMEOUT 60)
    endif()
  endforeach()
  file(GLOB_RECURSE test_scripts CONFIGURE_DEPENDS ${label}/*_test.sh)
  foreach(script ${test_scripts})
    get_filename_component(name ${script} NAME_WE)
    add_test(NAME ${label}_${name} COMMAND bash ${script})
    set_tests_properties(${label}_${name} PROPERTIES LABELS ${label} TIMEOUT 900 SKIP_RETURN_CODE 77
                         ENVIRONMENT "${SCRIPT_ENV}")
  endforeach()
endforeach()
