# The gaitlab command line: parses options, calls the jobs of learn/ (and below), prints. The only
# code that links CLI11. Ends up at build/gaitlab.
file(GLOB _cli_src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
add_executable(gaitlab ${_cli_src})
target_link_libraries(gaitlab PRIVATE gaitlab_learn gaitlab_runtime CLI11::CLI11)
target_compile_options(gaitlab PRIVATE ${GAITLAB_WARNINGS})
if(TARGET gaitlab_mpi)
  target_link_libraries(gaitlab PRIVATE gaitlab_mpi)
endif()
target_compile_definitions(gaitlab PRIVATE GAITLAB_DATA_DIR="${PROJECT_SOURCE_DIR}/data")
set_target_properties(gaitlab PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
