# Google Benchmark programs (not in ctest): run them by hand, in Release.
file(GLOB _bench CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
foreach(_src ${_bench})
  get_filename_component(_name ${_src} NAME_WE)
  add_executable(${_name} ${_src})
  target_link_libraries(${_name} PRIVATE gaitlab_learn gaitlab_runtime benchmark::benchmark)
  target_compile_options(${_name} PRIVATE ${GAITLAB_WARNINGS})
  target_compile_definitions(${_name} PRIVATE GAITLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
