# plant: URDF -> Simbody model, compliant contact, integration, dynamics queries.
gaitlab_module(plant gaitlab_lib ${Simbody_LIBRARIES} urdfdom::urdfdom_model tinyxml console_bridge)
if(TARGET gaitlab_plant)
  get_target_property(_type gaitlab_plant TYPE)
  if(NOT _type STREQUAL "INTERFACE_LIBRARY")
    target_include_directories(gaitlab_plant SYSTEM PUBLIC ${Simbody_INCLUDE_DIR})
  endif()
endif()

# Optional: PNG height maps (ground.type = map) through libpng; CSV maps need nothing.
find_package(PNG QUIET)
set(GAITLAB_USES_PNG ${PNG_FOUND} CACHE INTERNAL "the plant links libpng (the package config finds it)")
if(PNG_FOUND)
  target_link_libraries(gaitlab_plant PRIVATE PNG::PNG)
  target_compile_definitions(gaitlab_plant PRIVATE GAITLAB_HAVE_PNG)
else()
  message(STATUS "gaitlab: libpng not found (optional: PNG height maps; scripts/setup.sh installs it)")
endif()

# Optional: the same robot in MuJoCo (Debian libmujoco-dev) for `gaitlab bench --compare mujoco`
# and a cross-check of the URDF loader. Nothing else needs it.
find_package(mujoco QUIET)
if(TARGET mujoco::mujoco)
  set(GAITLAB_USES_MUJOCO ON CACHE INTERNAL "the plant links MuJoCo (the package config finds it)")
  include(${CMAKE_CURRENT_SOURCE_DIR}/mujoco/mujoco_includes.cmake)
  message(STATUS "gaitlab: MuJoCo ${mujoco_VERSION} found: bench --compare mujoco enabled")
  target_sources(gaitlab_plant PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/mujoco/mujoco_plant.cpp)
  target_link_libraries(gaitlab_plant PUBLIC mujoco::mujoco)
  target_compile_definitions(gaitlab_plant PUBLIC GAITLAB_HAVE_MUJOCO)
else()
  set(GAITLAB_USES_MUJOCO OFF CACHE INTERNAL "the plant links MuJoCo (the package config finds it)")
  message(STATUS "gaitlab: MuJoCo not found (optional; scripts/setup.sh --with mujoco installs it)")
endif()
