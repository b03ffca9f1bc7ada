# A project of a gaitlab user: built against an installed gaitlab (find_package), by
# test/install/install_test.sh.
cmake_minimum_required(VERSION 3.16)
project(gaitlab_consumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
find_package(gaitlab 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE gaitlab::learn gaitlab::runtime)
# A controller needs only the runtime: Eigen and nlohmann-json, no Simbody or Ceres.
add_executable(controller controller.cpp)
target_link_libraries(controller PRIVATE gaitlab::runtime)
target_compile_definitions(consumer PRIVATE GAITLAB_DATA="${gaitlab_DATA_DIR}")
target_compile_definitions(controller PRIVATE GAITLAB_DATA="${gaitlab_DATA_DIR}")
