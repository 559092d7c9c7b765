# The building task interface: task-to-pose conversion, rejections, task files, status.
waco_test(test_task_interface
  SOURCES task_interface/tasks_test.cpp
  DEPS waco_task_interface waco_sim waco_test_support)
