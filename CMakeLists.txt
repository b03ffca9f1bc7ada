cmake_minimum_required(VERSION 3.16)
project(gaitlab VERSION 0.1.0 LANGUAGES CXX)

# Release unless told otherwise: the simulator is 10-50x slower in Debug.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
if(NOT CMAKE_BUILD_TYPE STREQUAL "Release")
  message(WARNING
    "\n*** gaitlab is being built as '${CMAKE_BUILD_TYPE}', not Release. ***\n"
    "*** Simulations and benchmarks will be much slower; figures are not comparable. ***\n")
endif()

# Debian builds libSimTKcommon without NDEBUG, and Simbody's State classes change layout with
# NDEBUG (StateImpl.h): code that includes Simbody headers must not define it, or the library
# and our code disagree on object layout and crash. Optimise fully, keep NDEBUG undefined, and
# switch Eigen's own assertions off instead.
string(REPLACE "-DNDEBUG" "" CMAKE_CXX_FLAGS_RELEASE "${CMAKE_CXX_FLAGS_RELEASE}")
string(REPLACE "-DNDEBUG" "" CMAKE_CXX_FLAGS_RELWITHDEBINFO "${CMAKE_CXX_FLAGS_RELWITHDEBINFO}")
if(CMAKE_BUILD_TYPE STREQUAL "Release")
  add_compile_definitions(EIGEN_NO_DEBUG GAITLAB_RELEASE_BUILD)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(GAITLAB_BUILD_TESTS "Build the GoogleTest suites" ON)
option(GAITLAB_FUZZ "Build the libFuzzer harnesses of test/fuzz (clang; see scripts/fuzz.sh)" OFF)

# Third-party packages (all from Debian; see scripts/setup.sh).
find_package(Simbody REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(Ceres REQUIRED)
find_package(urdfdom REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Threads REQUIRED)

# Project code is clean under -Wall -Wextra; third-party headers are SYSTEM.
set(GAITLAB_WARNINGS -Wall -Wextra)

# gaitlab_module(NAME DEPS...): one library per module folder, built from every .cpp in it.
# Public headers are the .h files of the folder, included as "module/file.h".
function(gaitlab_module name)
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  if(_src)
    add_library(gaitlab_${name} ${_src})
    target_include_directories(gaitlab_${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                               $<INSTALL_INTERFACE:include/gaitlab>)
    target_link_libraries(gaitlab_${name} PUBLIC ${ARGN})
    target_compile_options(gaitlab_${name} PRIVATE ${GAITLAB_WARNINGS})
  else()
    add_library(gaitlab_${name} INTERFACE)
    target_link_libraries(gaitlab_${name} INTERFACE ${ARGN})
  endif()
endfunction()

# gaitlab_tests(DEPS...): one GoogleTest executable per test_*.cpp in the folder.
function(gaitlab_tests)
  file(GLOB _tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
  foreach(_t ${_tests})
    get_filename_component(_name ${_t} NAME_WE)
    add_executable(${_name} ${_t})
    target_link_libraries(${_name} PRIVATE ${ARGN} GTest::gtest GTest::gtest_main Threads::Threads)
    target_compile_options(${_name} PRIVATE ${GAITLAB_WARNINGS})
    target_compile_definitions(${_name} PRIVATE
      GAITLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    gtest_discover_tests(${_name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  endforeach()
endfunction()

# Optional: the Python module (learn/python/, pybind11 from Debian), built for Debian's own
# python3 (where Debian's NumPy is) unless PYTHON_EXECUTABLE says otherwise. It links the static
# module libraries into a shared object, so they are compiled position-independent when it is built.
if(NOT DEFINED PYTHON_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(PYTHON_EXECUTABLE /usr/bin/python3)
endif()
find_package(pybind11 CONFIG QUIET)
if(pybind11_FOUND)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
endif()

add_subdirectory(lib)
add_subdirectory(plant)
add_subdirectory(gait)
add_subdirectory(learn)

# ---- cmake --install: headers, libraries, the CLI, the robots and a package config -------------
# find_package(gaitlab) then gives gaitlab::lib, gaitlab::plant, gaitlab::gait, gaitlab::learn
# (Simbody, Ceres, urdfdom, ...) and gaitlab::runtime (Eigen and nlohmann-json only). Headers are
# included as in the tree ("plant/plant.h"), from PREFIX/include/gaitlab; the robots and plot
# scripts go to PREFIX/share/gaitlab, where the installed CLI finds them.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)
set(_gaitlab_libs gaitlab_lib gaitlab_plant gaitlab_gait gaitlab_learn gaitlab_runtime)
foreach(_t ${_gaitlab_libs})
  string(REPLACE "gaitlab_" "" _short ${_t})
  set_target_properties(${_t} PROPERTIES EXPORT_NAME ${_short})
endforeach()
# Simbody's Debian build keeps NDEBUG undefined and its State classes change layout with it (see
# above): a consumer's Release -DNDEBUG is taken back for everything that sees Simbody headers.
target_compile_options(gaitlab_plant INTERFACE $<INSTALL_INTERFACE:-UNDEBUG>)
install(TARGETS ${_gaitlab_libs} EXPORT gaitlabTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
install(TARGETS gaitlab RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(EXPORT gaitlabTargets NAMESPACE gaitlab:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gaitlab)
install(DIRECTORY lib plant gait learn DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/gaitlab
        FILES_MATCHING PATTERN "*.h" PATTERN "cli" EXCLUDE PATTERN "replay" EXCLUDE)
install(DIRECTORY data/robots scripts/plots DESTINATION ${CMAKE_INSTALL_DATADIR}/gaitlab)
# (The data folder is set before the dependencies: their own package configs reset PACKAGE_PREFIX_DIR.)
set(_gaitlab_config [=[
@PACKAGE_INIT@
set_and_check(gaitlab_DATA_DIR "@PACKAGE_CMAKE_INSTALL_DATADIR@/gaitlab")
include(CMakeFindDependencyMacro)
find_dependency(Simbody)
find_dependency(Eigen3 3.3 NO_MODULE)
find_dependency(Ceres)
find_dependency(urdfdom)
find_dependency(nlohmann_json 3)
find_dependency(yaml-cpp)
find_dependency(Threads)
]=])
if(GAITLAB_USES_PNG)
  string(APPEND _gaitlab_config "find_dependency(PNG)\n")
endif()
if(GAITLAB_USES_MUJOCO)
  # Debian's MuJoCo config names an include folder its package does not ship: the same fix as here.
  string(APPEND _gaitlab_config [=[
find_dependency(mujoco)
include("${CMAKE_CURRENT_LIST_DIR}/mujoco_includes.cmake")
]=])
  install(FILES plant/mujoco/mujoco_includes.cmake DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gaitlab)
endif()
string(APPEND _gaitlab_config [=[
include("${CMAKE_CURRENT_LIST_DIR}/gaitlabTargets.cmake")
]=])
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/gaitlabConfig.cmake.in "${_gaitlab_config}")
configure_package_config_file(${CMAKE_CURRENT_BINARY_DIR}/gaitlabConfig.cmake.in
                              ${CMAKE_CURRENT_BINARY_DIR}/gaitlabConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gaitlab
                              PATH_VARS CMAKE_INSTALL_DATADIR)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/gaitlabConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/gaitlabConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/gaitlabConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/gaitlab)

if(GAITLAB_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(test)
endif()

if(GAITLAB_FUZZ)
  enable_testing()
  add_subdirectory(test/fuzz)
endif()
