# plant: URDF -> Simbody model, compliant contact, integration, dynamics queries.
gaitlab_module(plant gaitlab_lib ${Simbody_LIBRARIES} urdfdom::urdfdom_model tinyxml console_bridge)
if(TARGET gaitlab_plant)
  get_target_property(_type gaitlab_plant TYPE)
  if(NOT _type STREQUAL "INTERFACE_LIBRARY")
    target_include_directories(gaitlab_plant SYSTEM PUBLIC ${Simbody_INCLUDE_DIR})
  endif()
endif()
