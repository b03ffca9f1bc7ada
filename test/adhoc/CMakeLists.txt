# Exploratory programs and known limitations, measured: built with the tests, never run by
# ctest (as Simbody's tests/adhoc/). Each file opens with what it shows and how to read it.
file(GLOB _adhoc CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
foreach(_src ${_adhoc})
  get_filename_component(_name ${_src} NAME_WE)
  add_executable(adhoc_${_name} ${_src})
  target_link_libraries(adhoc_${_name} PRIVATE gaitlab_plant)
  target_compile_options(adhoc_${_name} PRIVATE ${GAITLAB_WARNINGS})
  target_compile_definitions(adhoc_${_name} PRIVATE GAITLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endforeach()
