# The autonomy stack. It sees the robot only through hal_iface and never includes
# a MuJoCo header. common/ is shared geometry and may be used by sim/ too.
add_subdirectory(common)
add_subdirectory(localization)
add_subdirectory(estimation)
