# lib: shared foundation (errors, parameter groups, file I/O, progress, parallel loops, gnuplot).
add_library(gaitlab_lib atomic_file.cpp config.cpp dir_lock.cpp io.cpp plot.cpp progress.cpp)
target_include_directories(gaitlab_lib PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/gaitlab>)
target_link_libraries(gaitlab_lib PUBLIC nlohmann_json::nlohmann_json Eigen3::Eigen PRIVATE yaml-cpp)
target_compile_options(gaitlab_lib PRIVATE ${GAITLAB_WARNINGS})
set_source_files_properties(plot.cpp PROPERTIES COMPILE_DEFINITIONS GAITLAB_PLOT_DIR="${PROJECT_SOURCE_DIR}/scripts/plots")
