# Debian's MuJoCo package config names /usr/include/libqhull_r/ (from libqhull-dev, which
# MuJoCo's public headers do not need): keep only the include folders of mujoco::mujoco that
# exist. Included by plant/CMakeLists.txt and by the installed gaitlabConfig.cmake.
get_target_property(_gaitlab_mj_inc mujoco::mujoco INTERFACE_INCLUDE_DIRECTORIES)
set(_gaitlab_mj_ok)
foreach(_d ${_gaitlab_mj_inc})
  if(EXISTS "${_d}")
    list(APPEND _gaitlab_mj_ok "${_d}")
  endif()
endforeach()
set_target_properties(mujoco::mujoco PROPERTIES INTERFACE_INCLUDE_DIRECTORIES "${_gaitlab_mj_ok}")
