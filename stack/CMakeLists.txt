# The autonomy stack. It sees the robot only through hal_iface, builds on common/
# and never includes a MuJoCo header (cmake/WacoLayering.cmake checks both).
add_subdirectory(concurrency)
add_subdirectory(localization)
add_subdirectory(estimation)
# Modules developed in parallel register themselves by existing.
foreach(module planning mpc control arm_motion fine_localization task_interface manager rosbridge)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${module}/CMakeLists.txt)
    add_subdirectory(${module})
  endif()
endforeach()
