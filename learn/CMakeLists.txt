# learn: PI2, costs, rollouts, Ceres speed generalisation, gait tables.
gaitlab_module(learn gaitlab_gait Ceres::ceres Threads::Threads)
add_subdirectory(cli)

# The replay page (learn/replay.h): its template and script, and three.js with the controls and
# loaders it inlines, are carried in the binary (assembled in with .incbin). three.js comes from
# Debian's libjs-three (scripts/setup.sh installs it); without it, pages are refused with one line.
set(_replay_assets ${CMAKE_CURRENT_SOURCE_DIR}/replay/replay.html ${CMAKE_CURRENT_SOURCE_DIR}/replay/replay.js)
set(_replay_defs GAITLAB_REPLAY_HTML="${CMAKE_CURRENT_SOURCE_DIR}/replay/replay.html"
                 GAITLAB_REPLAY_JS="${CMAKE_CURRENT_SOURCE_DIR}/replay/replay.js")
find_path(GAITLAB_THREE_DIR three.min.js PATHS /usr/share/javascript/three NO_DEFAULT_PATH)
set(_three_files three.min.js examples/js/controls/OrbitControls.js examples/js/loaders/STLLoader.js
                 examples/js/loaders/TGALoader.js examples/js/loaders/ColladaLoader.js)
set(_three_ok ${GAITLAB_THREE_DIR})
foreach(_f ${_three_files})
  if(NOT GAITLAB_THREE_DIR OR NOT EXISTS "${GAITLAB_THREE_DIR}/${_f}")
    set(_three_ok "")
  else()
    list(APPEND _replay_assets "${GAITLAB_THREE_DIR}/${_f}")
  endif()
endforeach()
if(_three_ok)
  message(STATUS "gaitlab: three.js found in ${GAITLAB_THREE_DIR}: replay pages enabled")
  list(APPEND _replay_defs GAITLAB_THREE_DIR="${GAITLAB_THREE_DIR}")
else()
  message(STATUS "gaitlab: three.js not found (Debian libjs-three; scripts/setup.sh installs it): no replay pages")
endif()
set_source_files_properties(${CMAKE_CURRENT_SOURCE_DIR}/replay.cpp PROPERTIES
  COMPILE_DEFINITIONS "${_replay_defs}" OBJECT_DEPENDS "${_replay_assets}")

# The gait-table runtime (learn/runtime/gait_runtime.h): Eigen and nlohmann-json only, for a
# robot's controller; reads the runtime.json that fit/table write (SpeedModel::RuntimeJson).
add_library(gaitlab_runtime ${CMAKE_CURRENT_SOURCE_DIR}/runtime/gait_runtime.cpp)
target_include_directories(gaitlab_runtime PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/gaitlab>)
target_link_libraries(gaitlab_runtime PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
target_compile_options(gaitlab_runtime PRIVATE ${GAITLAB_WARNINGS})

# The Python module `gaitlab` (learn/python/gaitlab_module.cpp) into build/python/, when pybind11
# is found (scripts/setup.sh installs pybind11-dev and python3-numpy). It shares the CLI's robot
# and parameter plumbing (cli/common.cpp).
if(pybind11_FOUND)
  pybind11_add_module(gaitlab_python ${CMAKE_CURRENT_SOURCE_DIR}/python/gaitlab_module.cpp
                      ${CMAKE_CURRENT_SOURCE_DIR}/cli/common.cpp)
  set_target_properties(gaitlab_python PROPERTIES OUTPUT_NAME gaitlab LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/python)
  target_link_libraries(gaitlab_python PRIVATE gaitlab_learn gaitlab_runtime CLI11::CLI11)
  target_compile_definitions(gaitlab_python PRIVATE GAITLAB_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
  set(GAITLAB_PYTHON ${PYTHON_EXECUTABLE} CACHE INTERNAL "the interpreter the Python module is built for")
  message(STATUS "gaitlab: pybind11 ${pybind11_VERSION} found: Python module for ${PYTHON_EXECUTABLE}")
else()
  set(GAITLAB_PYTHON "" CACHE INTERNAL "the interpreter the Python module is built for")
  message(STATUS "gaitlab: pybind11 not found (optional: the Python module; scripts/setup.sh installs it)")
endif()
