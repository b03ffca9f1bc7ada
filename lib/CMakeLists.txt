# lib: shared foundation (errors, parameter groups, file I/O, progress, parallel loops, the
# processes of a run, gnuplot).
add_library(gaitlab_lib atomic_file.cpp cluster.cpp config.cpp dir_lock.cpp io.cpp plot.cpp progress.cpp)
target_include_directories(gaitlab_lib PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}> $<INSTALL_INTERFACE:include/gaitlab>)
target_link_libraries(gaitlab_lib PUBLIC nlohmann_json::nlohmann_json Eigen3::Eigen PRIVATE yaml-cpp)
target_compile_options(gaitlab_lib PRIVATE ${GAITLAB_WARNINGS})
set_source_files_properties(plot.cpp PROPERTIES COMPILE_DEFINITIONS GAITLAB_PLOT_DIR="${PROJECT_SOURCE_DIR}/scripts/plots")

# Optional: the MPI backend of lib/cluster.h (Debian's OpenMPI), linked into the CLI only.
set(MPI_CXX_SKIP_MPICXX ON)  # the C API only (no deprecated C++ bindings)
find_package(MPI COMPONENTS CXX QUIET)
if(MPI_CXX_FOUND)
  add_library(gaitlab_mpi STATIC mpi/mpi_cluster.cpp)
  target_link_libraries(gaitlab_mpi PUBLIC gaitlab_lib PRIVATE MPI::MPI_CXX Threads::Threads)
  target_compile_options(gaitlab_mpi PRIVATE ${GAITLAB_WARNINGS})
  target_compile_definitions(gaitlab_mpi INTERFACE GAITLAB_HAVE_MPI)
  set(GAITLAB_HAVE_MPI ON PARENT_SCOPE)
  message(STATUS "gaitlab: MPI found (${MPI_CXX_LIBRARIES}): mpirun -n N gaitlab learn|table|evaluate|stress")
else()
  message(STATUS "gaitlab: MPI not found: no mpirun scale-out (install libopenmpi-dev)")
endif()
