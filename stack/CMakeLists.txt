# The autonomy stack. It sees the robot only through hal_iface and never includes
# a MuJoCo header. common/ is shared geometry and may be used by sim/ too.
add_subdirectory(common)
add_subdirectory(localization)
add_subdirectory(estimation)
# Modules developed in parallel register themselves by existing.
foreach(module planning mpc control arm_motion fine_localization task_interface manager rosbridge)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
