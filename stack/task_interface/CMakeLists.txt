# The building task interface: task files to end-effector poses, validation, status.
waco_module(waco_task_interface
  SOURCES src/tasks.cpp
  DEPS waco_common waco_fine_localization)
