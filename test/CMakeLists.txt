add_subdirectory(lib)
add_subdirectory(plant)
add_subdirectory(gait)
add_subdirectory(learn)

# No project file refers to anything outside the repository.
add_test(NAME SelfContained COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/self_contained_test.sh ${PROJECT_SOURCE_DIR})

# End-to-end CLI checks, one entry per subcommand (test/cli/<name>_test.sh, helpers in
# test/cli/lib.sh), so that a failure names the subcommand; Cli.errors holds the bad-input
# checks shared by all of them, Cli.bad_numbers the numbers and unwritable outputs that must be
# refused with one line naming the option, Cli.bad_input hostile files and values (huge, endless,
# deeply nested, malformed).
foreach(_cli info robot contact dynamics bench simulate replay learn fit table evaluate stress runtime errors bad_numbers bad_input)
  add_test(NAME Cli.${_cli}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli/${_cli}_test.sh $<TARGET_FILE:gaitlab> ${PROJECT_SOURCE_DIR})
  set_tests_properties(Cli.${_cli} PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
endforeach()

# Known limitations and exploratory programs: built, never run by ctest.
add_subdirectory(adhoc)

# Google Benchmark programs of the hot paths (outside ctest), when libbenchmark is installed.
option(GAITLAB_BUILD_BENCH "Build the Google Benchmark programs under test/bench" ON)
if(GAITLAB_BUILD_BENCH)
  find_package(benchmark QUIET)
  if(benchmark_FOUND)
    add_subdirectory(bench)
  else()
    message(STATUS "Google Benchmark not found: test/bench not built (Debian: libbenchmark-dev)")
  endif()
endif()

# The 3-D replay pages in headless Chromium (test/browser/): skipped (exit 77) without Chromium
# or without three.js in the build.
foreach(_case hyq anymal_b solo12 csv stress learn table mesh)
  add_test(NAME Browser.${_case}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/browser/browser_test.sh $<TARGET_FILE:gaitlab> ${PROJECT_SOURCE_DIR} ${_case})
  set_tests_properties(Browser.${_case} PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77)
endforeach()

# cmake --install into a scratch prefix and a consumer project built against it (find_package).
add_test(NAME Install.consumer
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/install/install_test.sh ${CMAKE_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(Install.consumer PROPERTIES TIMEOUT 600)

# mpirun --oversubscribe -n 3 on this machine (lib/cluster.h): DistributedMap's contract over ranks,
# results equal to one process's for learn/table/evaluate/stress, a killed rank and --resume.
# Skipped (77) without mpirun or without MPI in the build.
foreach(_mode determinism killed_worker)
  add_test(NAME Mpi.${_mode}
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/mpi_test.sh $<TARGET_FILE:gaitlab> ${PROJECT_SOURCE_DIR} ${_mode})
  # one MPI job at a time: three ranks each already oversubscribe a 2-core runner
  set_tests_properties(Mpi.${_mode} PROPERTIES TIMEOUT 300 SKIP_RETURN_CODE 77 RESOURCE_LOCK mpi)
endforeach()
if(TARGET gaitlab_mpi)
  add_executable(mpi_map_check mpi/map_check.cpp)
  target_link_libraries(mpi_map_check PRIVATE gaitlab_mpi)
  target_compile_options(mpi_map_check PRIVATE ${GAITLAB_WARNINGS})
  add_test(NAME Mpi.map COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/mpi/run_mpi.sh 3 $<TARGET_FILE:mpi_map_check>)
  set_tests_properties(Mpi.map PROPERTIES TIMEOUT 120 SKIP_RETURN_CODE 77 RESOURCE_LOCK mpi)
else()
  add_test(NAME Mpi.map COMMAND sh -c "echo 'SKIP: no MPI in this build (scripts/setup.sh installs libopenmpi-dev)'; exit 77")
  set_tests_properties(Mpi.map PROPERTIES SKIP_RETURN_CODE 77)
endif()

# The Python module (learn/python/) against the CLI, when pybind11 was found.
if(GAITLAB_PYTHON)
  add_test(NAME Python.module
           COMMAND ${GAITLAB_PYTHON} ${CMAKE_CURRENT_SOURCE_DIR}/python/test_python.py $<TARGET_FILE:gaitlab> ${PROJECT_SOURCE_DIR})
  set_tests_properties(Python.module PROPERTIES TIMEOUT 300 ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python")
else()
  add_test(NAME Python.module COMMAND sh -c "echo 'SKIP: pybind11 not found (scripts/setup.sh installs pybind11-dev python3-numpy)'; exit 77")
  set_tests_properties(Python.module PROPERTIES SKIP_RETURN_CODE 77)
endif()
