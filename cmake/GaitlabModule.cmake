# gaitlab_module(NAME DEPS...): one library per module folder, built from every .cpp in it.
# Public headers are the .h files of the folder, included as "module/file.h".
function(gaitlab_module name)
  file(GLOB _src CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
  if(_src)
    add_library(gaitlab_${name} ${_src})
    target_include_directories(gaitlab_${name} PUBLIC ${PROJECT_SOURCE_DIR})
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
      GAITLAB_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
      GAITLAB_SHARED_DIR="${PROJECT_SOURCE_DIR}/../shared")
    gtest_discover_tests(${_name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
  endforeach()
endfunction()
