# The bad-input corpus (issue #23): one case a call, one ctest test a case
# (bad_input.<name>, tests/bad_inputs/CMakeLists.txt). Each names the bad input
# (a committed file under this folder, or one run_case.sh generates at test time
# into @GEN@), the command it is given to, the exit code it must end with and a
# regex (grep -E) its message must match: the file, the field or line, and the
# value. Exit codes: 1 runtime error (a results.json, the installation's robot
# model), 2 usage or configuration error (README).
#
#   bad_input(<name> <exit-code> <regex> [SETUP <step>...] [ENV <VAR=value>...] CMD <waco arguments...>)
#
# A regex holds no ";" (CMake's list separator): write "." for it.

# --- Scenario YAML: syntax, structure, size, files that are not files (waco validate)
bad_input(unclosed_flow 2 "unclosed_flow\\.yaml:[0-9]+: YAML syntax error: end of map flow not found"
  CMD "validate" "@IN@/scenario/unclosed_flow.yaml")
bad_input(tab_indent 2 "tab_indent\\.yaml:8: YAML syntax error"
  CMD "validate" "@IN@/scenario/tab_indent.yaml")
bad_input(bad_indent 2 "bad_indent\\.yaml:11: YAML syntax error: illegal map value"
  CMD "validate" "@IN@/scenario/bad_indent.yaml")
bad_input(unclosed_quote 2 "unclosed_quote\\.yaml:[0-9]+: YAML syntax error"
  CMD "validate" "@IN@/scenario/unclosed_quote.yaml")
bad_input(scalar_root 2 "scalar_root\\.yaml:2: <root>: a scenario file must be a mapping"
  CMD "validate" "@IN@/scenario/scalar_root.yaml")
bad_input(list_root 2 "list_root\\.yaml:2: <root>: a scenario file must be a mapping"
  CMD "validate" "@IN@/scenario/list_root.yaml")
bad_input(comment_only 2 "comment_only\\.yaml: <root>: a scenario file must be a mapping"
  CMD "validate" "@IN@/scenario/comment_only.yaml")
bad_input(alias_bomb 2 "alias_bomb\\.yaml:9: a: unknown key 'a'"
  CMD "validate" "@IN@/scenario/alias_bomb.yaml")
bad_input(alias_bomb_description 2 "alias_bomb_description\\.yaml:10: description: expected a string, got .*&1 \\[lol"
  CMD "validate" "@IN@/scenario/alias_bomb_description.yaml")
bad_input(alias_bomb_in_field 2 "alias_bomb_in_field\\.yaml:9: driver\\[0\\]: expected a mapping, got \\[&1"
  CMD "validate" "@IN@/scenario/alias_bomb_in_field.yaml")
bad_input(undefined_alias 2 "undefined_alias\\.yaml:6: YAML syntax error: the referenced anchor is not defined"
  CMD "validate" "@IN@/scenario/undefined_alias.yaml")
bad_input(duplicate_key 2 "duplicate_key\\.yaml:6: key 'duration_s' appears twice \\(first at line 5\\)"
  CMD "validate" "@IN@/scenario/duplicate_key.yaml")
bad_input(duplicate_key_nested 2 "duplicate_key_nested\\.yaml:9: key 'x_m' appears twice \\(first at line 7\\)"
  CMD "validate" "@IN@/scenario/duplicate_key_nested.yaml")
bad_input(two_documents 2 "two_documents\\.yaml:9: a second YAML document"
  CMD "validate" "@IN@/scenario/two_documents.yaml")
bad_input(deep_flow 2 "deep_flow\\.yaml:9: YAML nested deeper than 64 levels"
  CMD "validate" "@IN@/scenario/deep_flow.yaml")
bad_input(binary_scenario 2 "binary\\.yaml:[0-9]+: byte [0-9]+ is NUL: not a text \\(YAML\\) file"
  SETUP "bytes binary.yaml 4096 7"
  CMD "validate" "@GEN@/binary.yaml")
bad_input(zeros_scenario 2 "zeros\\.yaml:1: byte 0 is NUL"
  SETUP "sparse zeros.yaml 1024"
  CMD "validate" "@GEN@/zeros.yaml")
bad_input(empty_scenario 2 "empty\\.yaml: <root>: a scenario file must be a mapping"
  SETUP "sparse empty.yaml 0"
  CMD "validate" "@GEN@/empty.yaml")
bad_input(huge_scenario 2 "huge\\.yaml: cannot open: .*(larger|limit|MiB|bytes)"
  SETUP "sparse huge.yaml 70000000"
  CMD "validate" "@GEN@/huge.yaml")
bad_input(deep_indent_scenario 2 "deep\\.yaml:[0-9]+: YAML nested deeper than 64 levels"
  SETUP "deepyaml deep.yaml 500"
  CMD "validate" "@GEN@/deep.yaml")
bad_input(dev_zero_scenario 2 "/dev/zero: cannot open: is a character device"
  CMD "validate" "/dev/zero")
bad_input(fifo_scenario 2 "fifo\\.yaml: cannot open: is a named pipe \\(FIFO\\)"
  SETUP "fifo fifo.yaml"
  CMD "validate" "@GEN@/fifo.yaml")
bad_input(directory_scenario 2 "scenario: File is actually a directory: .*bad_inputs/scenario"
  CMD "validate" "@IN@/scenario")
bad_input(missing_scenario 2 "scenario: File does not exist: /no/such/scenario\\.yaml"
  CMD "validate" "/no/such/scenario.yaml")
bad_input(fifo_as_run_scenario 2 "fifo\\.yaml: cannot open: is a named pipe \\(FIFO\\)"
  SETUP "fifo fifo.yaml"
  CMD "run" "@GEN@/fifo.yaml" "--no-render" "-q" "--out" "@GEN@/out")

# --- Scenario fields: missing, unknown, wrong types, NaN, Inf and absurd values
bad_input(missing_name 2 "missing_name\\.yaml: name: the scenario needs a name"
  CMD "validate" "@IN@/scenario/missing_name.yaml")
bad_input(missing_site 2 "missing_site\\.yaml: site: the scenario must name a site file"
  CMD "validate" "@IN@/scenario/missing_site.yaml")
bad_input(site_not_found 2 "site_not_found\\.yaml:3: site: cannot load site: .*/no_such_site\\.yaml: cannot open: no such file"
  CMD "validate" "@IN@/scenario/site_not_found.yaml")
bad_input(site_is_directory 2 "site_is_directory\\.yaml:3: site: cannot load site: .*/site: cannot open: is a directory"
  CMD "validate" "@IN@/scenario/site_is_directory.yaml")
bad_input(unknown_top_key 2 "unknown_top_key\\.yaml:9: durration_s: unknown key 'durration_s'"
  CMD "validate" "@IN@/scenario/unknown_top_key.yaml")
bad_input(unknown_start_key 2 "unknown_start_key\\.yaml:6: start\\.z_m: unknown key 'z_m'"
  CMD "validate" "@IN@/scenario/unknown_start_key.yaml")
bad_input(duration_string 2 "duration_string\\.yaml:4: duration_s: expected a number, got 'ten seconds'"
  CMD "validate" "@IN@/scenario/duration_string.yaml")
bad_input(duration_zero 2 "duration_zero\\.yaml:4: duration_s: must be in \\(0, 86400\\] s, got 0"
  CMD "validate" "@IN@/scenario/duration_zero.yaml")
bad_input(duration_negative 2 "duration_negative\\.yaml:4: duration_s: must be in \\(0, 86400\\] s, got -5"
  CMD "validate" "@IN@/scenario/duration_negative.yaml")
bad_input(duration_nan 2 "duration_nan\\.yaml:4: duration_s: must be finite, got '\\.nan'"
  CMD "validate" "@IN@/scenario/duration_nan.yaml")
bad_input(duration_huge 2 "duration_huge\\.yaml:4: duration_s: must be in \\(0, 86400\\] s, got 1000000000"
  CMD "validate" "@IN@/scenario/duration_huge.yaml")
bad_input(seed_negative 2 "seed_negative\\.yaml:3: seed: expected a[n]? integer, got '-1'"
  CMD "validate" "@IN@/scenario/seed_negative.yaml")
bad_input(seed_float 2 "seed_float\\.yaml:3: seed: expected a[n]? integer, got '1\\.5'"
  CMD "validate" "@IN@/scenario/seed_float.yaml")
bad_input(start_x_nan 2 "start_x_nan\\.yaml:6: start\\.x_m: must be finite, got '\\.nan'"
  CMD "validate" "@IN@/scenario/start_x_nan.yaml")
bad_input(start_yaw_inf 2 "start_yaw_inf\\.yaml:6: start\\.yaw_deg: must be finite, got '\\.inf'"
  CMD "validate" "@IN@/scenario/start_yaw_inf.yaml")
bad_input(start_yaw_1e308 2 "start_yaw_1e308\\.yaml:6: start\\.yaw_deg: yaw_deg = 1e308: beyond 4e\\+06 rad a heading cannot be wrapped"
  CMD "validate" "@IN@/scenario/start_yaw_1e308.yaml")
bad_input(start_yaw_overflow 2 "start_yaw_overflow\\.yaml:6: start\\.yaw_deg: expected a number, got '1e400'"
  CMD "validate" "@IN@/scenario/start_yaw_overflow.yaml")
bad_input(start_outside_site 2 "start_outside_site\\.yaml:6: start: \\(1e\\+06, 1\\.55\\) lies outside x in \\[-0\\.25, 24\\.25\\] m, y in \\[-0\\.25, 16\\.25\\] m \\(the site .*hall\\.obj\\)"
  CMD "validate" "@IN@/scenario/start_outside_site.yaml")
bad_input(start_list 2 "start_list\\.yaml:6: start: expected a mapping, got \\[1\\.7, 1\\.55, -90\\]"
  CMD "validate" "@IN@/scenario/start_list.yaml")
bad_input(start_rad_and_deg 2 "start_rad_and_deg\\.yaml:6: start\\.yaw_deg: give either 'yaw_rad' or 'yaw_deg', not both"
  CMD "validate" "@IN@/scenario/start_rad_and_deg.yaml")
bad_input(driver_not_list 2 "driver_not_list\\.yaml:7: driver: expected a list, got \\{action: stop"
  CMD "validate" "@IN@/scenario/driver_not_list.yaml")
bad_input(driver_unknown_action 2 "driver_unknown_action\\.yaml:9: driver\\[1\\]\\.action: 'fly' is not one of"
  CMD "validate" "@IN@/scenario/driver_unknown_action.yaml")
bad_input(driver_missing_action 2 "driver_missing_action\\.yaml:8: driver\\[0\\]: a step needs an action"
  CMD "validate" "@IN@/scenario/driver_missing_action.yaml")
bad_input(driver_v_1e6 2 "driver_v_1e6\\.yaml:8: driver\\[0\\]: v_mps = 1e\\+06, omega_radps = 0 turn a wheel at .* above the limit 6 rad/s .*drives\\.yaml"
  CMD "validate" "@IN@/scenario/driver_v_1e6.yaml")
bad_input(driver_v_beyond_limit 2 "driver_v_beyond_limit\\.yaml:8: driver\\[0\\]: v_mps = -5, .* above the limit 6 rad/s \\(at most 0\\.99 m/s"
  CMD "validate" "@IN@/scenario/driver_v_beyond_limit.yaml")
bad_input(driver_omega_1e6 2 "driver_omega_1e6\\.yaml:8: driver\\[0\\]: v_mps = 0, omega_radps = 1e\\+06 turn a wheel"
  CMD "validate" "@IN@/scenario/driver_omega_1e6.yaml")
bad_input(driver_duration_negative 2 "driver_duration_negative\\.yaml:8: driver\\[0\\]: duration_s = -1"
  CMD "validate" "@IN@/scenario/driver_duration_negative.yaml")
bad_input(driver_arm_q_count 2 "driver_arm_q_count\\.yaml:9: driver\\[1\\]: q_rad \\(or q_deg\\) needs 6 joint angles for action 'arm', got 5"
  CMD "validate" "@IN@/scenario/driver_arm_q_count.yaml")
bad_input(driver_arm_q_nan 2 "driver_arm_q_nan\\.yaml:8: driver\\[0\\]\\.q_deg\\[1\\]: must be finite, got '\\.nan'"
  CMD "validate" "@IN@/scenario/driver_arm_q_nan.yaml")
bad_input(driver_arm_q_beyond_limits 2 "driver_arm_q_beyond_limits\\.yaml:8: driver\\[0\\]\\.q_rad: joint j2 = .*\\(1e\\+06 deg\\) is outside its limits .*waco\\.urdf"
  CMD "validate" "@IN@/scenario/driver_arm_q_beyond_limits.yaml")
bad_input(driver_lds_count_negative 2 "driver_lds_count_negative\\.yaml:8: driver\\[0\\]: count must be at least 1"
  CMD "validate" "@IN@/scenario/driver_lds_count_negative.yaml")
bad_input(driver_trigger_huge 2 "driver_trigger_huge\\.yaml:8: driver\\[0\\]\\.trigger_hz: 1e\\+09 Hz is above the physics rate 500 Hz"
  CMD "validate" "@IN@/scenario/driver_trigger_huge.yaml")
bad_input(driver_touch_v_huge 2 "driver_touch_v_huge\\.yaml:8: driver\\[0\\]: v_mps = 1e\\+06"
  CMD "validate" "@IN@/scenario/driver_touch_v_huge.yaml")
bad_input(record_gt_rate_1e9 2 "record_gt_rate_1e9\\.yaml:9: record\\.ground_truth_rate_hz: 1e\\+09 Hz is above the physics rate 500 Hz"
  CMD "validate" "@IN@/scenario/record_gt_rate_1e9.yaml")
bad_input(record_gt_rate_negative 2 "record_gt_rate_negative\\.yaml:9: record: ground_truth_rate_hz = -50"
  CMD "validate" "@IN@/scenario/record_gt_rate_negative.yaml")
bad_input(record_lidar_negative 2 "record_lidar_negative\\.yaml:9: record: lidar_every_n_scans must be >= 0"
  CMD "validate" "@IN@/scenario/record_lidar_negative.yaml")
bad_input(record_compression_unknown 2 "record_compression_unknown\\.yaml:9: record\\.mcap_compression: 'brotli' is not one of: zstd, lz4, none"
  CMD "validate" "@IN@/scenario/record_compression_unknown.yaml")
bad_input(record_zstd_level_30 2 "record_zstd_level_30\\.yaml:9: record: mcap_zstd_level = 30: must be -7\\.\\.22"
  CMD "validate" "@IN@/scenario/record_zstd_level_30.yaml")
bad_input(profile_sample_zero 2 "profile_sample_zero\\.yaml:9: profile: cpu_sample_every = 0: must be 1 to 1000000"
  CMD "validate" "@IN@/scenario/profile_sample_zero.yaml")
bad_input(record_thread_nice_25 2 "record_thread_nice_25\\.yaml:9: record: thread_nice = 25: must be 0\\.\\.19"
  CMD "validate" "@IN@/scenario/record_thread_nice_25.yaml")
bad_input(record_bool_string 2 "record_bool_string\\.yaml:9: record\\.imu: expected a boolean, got 'maybe'"
  CMD "validate" "@IN@/scenario/record_bool_string.yaml")
bad_input(render_huge 2 "render_huge\\.yaml:9: render: width/height must be within 64\\.\\.4096 pixels"
  CMD "validate" "@IN@/scenario/render_huge.yaml")
bad_input(render_int_overflow 2 "render_int_overflow\\.yaml:9: render\\.height: expected a[n]? integer, got '99999999999999999999'"
  CMD "validate" "@IN@/scenario/render_int_overflow.yaml")
bad_input(sim_unknown_key 2 "sim_unknown_key\\.yaml:11: sim\\.sensors\\.radar: unknown key 'radar'"
  CMD "validate" "@IN@/scenario/sim_unknown_key.yaml")
bad_input(sim_timestep_negative 2 "sim_timestep_negative\\.yaml:10: sim\\.physics: timestep_s = -0\\.002"
  CMD "validate" "@IN@/scenario/sim_timestep_negative.yaml")
bad_input(sim_timestep_huge 2 "sim_timestep_huge\\.yaml:10: sim\\.physics: timestep_s = 10"
  CMD "validate" "@IN@/scenario/sim_timestep_huge.yaml")
bad_input(sim_dropout_reversed 2 "sim_dropout_reversed\\.yaml:12: sim\\.sensors\\.lidar: dropouts_s\\[0\\] = \\[13"
  CMD "validate" "@IN@/scenario/sim_dropout_reversed.yaml")
bad_input(as_built_unknown_component 2 "as_built_unknown_component\\.yaml:11: as_built\\.components\\[0\\]\\.component: no component 'wall_Z'"
  CMD "validate" "@IN@/scenario/as_built_unknown_component.yaml")
bad_input(as_built_unknown_material 2 "as_built_unknown_material\\.yaml:11: as_built\\.components\\[0\\]\\.material: unknown material 'cheese'"
  CMD "validate" "@IN@/scenario/as_built_unknown_material.yaml")
bad_input(as_built_offset_1e12 2 "as_built_offset_1e12\\.yaml:11: as_built\\.components\\[0\\]\\.offset_m: an offset of 1e\\+12 m is larger than the site itself"
  CMD "validate" "@IN@/scenario/as_built_offset_1e12.yaml")
bad_input(as_built_rotation_nan 2 "as_built_rotation_nan\\.yaml:11: as_built\\.components\\[0\\]\\.rotation_deg\\[0\\]: must be finite, got '\\.nan'"
  CMD "validate" "@IN@/scenario/as_built_rotation_nan.yaml")
bad_input(as_built_rotation_huge 2 "as_built_rotation_huge\\.yaml:11: as_built\\.components\\[0\\]: rotation_rad larger than 0\\.5 rad"
  CMD "validate" "@IN@/scenario/as_built_rotation_huge.yaml")
bad_input(as_built_object_negative_size 2 "as_built_object_negative_size\\.yaml:11: as_built\\.objects\\[0\\]: size_m must be positive"
  CMD "validate" "@IN@/scenario/as_built_object_negative_size.yaml")
bad_input(as_built_object_huge 2 "as_built_object_huge\\.yaml:11: as_built\\.objects\\[0\\]: an object of 1e\\+09 m is larger than the site itself"
  CMD "validate" "@IN@/scenario/as_built_object_huge.yaml")
bad_input(as_built_object_far 2 "as_built_object_far\\.yaml:11: as_built\\.objects\\[0\\]\\.position_m: \\(1e\\+12, 2\\.5\\) lies outside x in"
  CMD "validate" "@IN@/scenario/as_built_object_far.yaml")
bad_input(as_built_object_shape 2 "as_built_object_shape\\.yaml:11: as_built\\.objects\\[0\\]: shape = 'torus'"
  CMD "validate" "@IN@/scenario/as_built_object_shape.yaml")
bad_input(obstacle_path_backwards 2 "obstacle_path_backwards\\.yaml:11: as_built\\.dynamic_obstacles\\[0\\]: path\\[1\\]\\.t_s = 1"
  CMD "validate" "@IN@/scenario/obstacle_path_backwards.yaml")
bad_input(station_unknown_location 2 "station_unknown_location\\.yaml:10: stations\\[0\\]\\.location: no reference point 'Z'"
  CMD "validate" "@IN@/scenario/station_unknown_location.yaml")
bad_input(station_job_type 2 "station_job_type\\.yaml:10: stations\\[0\\]\\.jobs\\[0\\]\\.type: 'paint' is not one of"
  CMD "validate" "@IN@/scenario/station_job_type.yaml")
bad_input(station_distance 2 "station_distance\\.yaml:10: stations\\[0\\]: base_distance_m = 40"
  CMD "validate" "@IN@/scenario/station_distance.yaml")
bad_input(task_unknown_location 2 "task_unknown_location\\.yaml:8: tasks\\[0\\]\\.location: no reference point 'Q' in the site"
  CMD "validate" "@IN@/scenario/task_unknown_location.yaml")
bad_input(task_unreachable 2 "task_unreachable\\.yaml:8: tasks\\[0\\]: task 't': position \\(1\\.700, 0\\.000, 40\\.000\\) is 37 m from the nearest face of 'wall_A'"
  CMD "validate" "@IN@/scenario/task_unreachable.yaml")
bad_input(task_off_component 2 "task_off_component\\.yaml:8: tasks\\[0\\]: task 't': position \\(5\\.000, 5\\.000, 1\\.000\\) is 5 m from"
  CMD "validate" "@IN@/scenario/task_off_component.yaml")
bad_input(task_type 2 "task_type\\.yaml:8: tasks\\[0\\]\\.type: 'weld' is not one of"
  CMD "validate" "@IN@/scenario/task_type.yaml")
bad_input(task_position_nan 2 "task_position_nan\\.yaml:8: tasks\\[0\\]\\.position_m\\[0\\]: must be finite, got '\\.nan'"
  CMD "validate" "@IN@/scenario/task_position_nan.yaml")
bad_input(task_file_missing 2 "task_file_missing\\.yaml:7: task_file: cannot load tasks: .*/no_such_tasks\\.yaml: cannot open: no such file"
  CMD "validate" "@IN@/scenario/task_file_missing.yaml")
bad_input(task_file_directory 2 "task_file_directory\\.yaml:7: task_file: cannot load tasks: .*/tasks: cannot open: is a directory"
  CMD "validate" "@IN@/scenario/task_file_directory.yaml")
bad_input(task_file_malformed 2 "task_file_malformed\\.yaml:7: task_file: cannot load tasks: .*/tasks/malformed\\.yaml:4: YAML syntax error"
  CMD "validate" "@IN@/scenario/task_file_malformed.yaml")
bad_input(task_file_wrong_section 2 "task_file_wrong_section\\.yaml:7: task_file: cannot load tasks: .*/tasks/wrong_section\\.yaml:2: goals: unknown key 'goals'"
  CMD "validate" "@IN@/scenario/task_file_wrong_section.yaml")
bad_input(tasks_and_task_file 2 "tasks_and_task_file\\.yaml:9: task_file: give either 'tasks' or 'task_file', not both"
  CMD "validate" "@IN@/scenario/tasks_and_task_file.yaml")
bad_input(goal_nan 2 "goal_nan\\.yaml:8: goals\\[0\\]\\.x_m: must be finite, got '\\.nan'"
  CMD "validate" "@IN@/scenario/goal_nan.yaml")
bad_input(goal_far 2 "goal_far\\.yaml:8: goals\\[0\\]: \\(1e\\+06, 3\\) lies outside x in"
  CMD "validate" "@IN@/scenario/goal_far.yaml")
bad_input(goal_yaw_huge 2 "goal_yaw_huge\\.yaml:8: goals\\[0\\]\\.yaw_deg: yaw_deg = 1e308: beyond 4e\\+06 rad a heading cannot be wrapped"
  CMD "validate" "@IN@/scenario/goal_yaw_huge.yaml")
bad_input(random_goals_huge 2 "random_goals_huge\\.yaml:7: random_goals: count must be in \\[0, 1000\\], got 1000000"
  CMD "validate" "@IN@/scenario/random_goals_huge.yaml")
bad_input(experiment_unknown_location 2 "experiment_unknown_location\\.yaml:7: experiment\\.locations\\[1\\]: no reference point 'Q'"
  CMD "validate" "@IN@/scenario/experiment_unknown_location.yaml")
bad_input(experiment_runs_negative 2 "experiment_runs_negative\\.yaml:7: experiment: runs must be in \\[0, 10000\\], got -2"
  CMD "validate" "@IN@/scenario/experiment_runs_negative.yaml")
bad_input(operator_unknown 2 "operator_unknown\\.yaml:10: operator\\[0\\]\\.command: 'explode' is not one of"
  CMD "validate" "@IN@/scenario/operator_unknown.yaml")
bad_input(operator_t_negative 2 "operator_t_negative\\.yaml:10: operator\\[0\\]: t_s must be >= 0"
  CMD "validate" "@IN@/scenario/operator_t_negative.yaml")
bad_input(hardware_baud 2 "hardware_baud\\.yaml:9: hardware: imu_baud = 12345: not a serial baud rate"
  CMD "validate" "@IN@/scenario/hardware_baud.yaml")
bad_input(hardware_unresolvable_host 2 "hardware_unresolvable_host\\.yaml:9: hardware: arm_cmd_udp: 'no-such-host\\.invalid:7501' is not HOST:PORT"
  CMD "validate" "@IN@/scenario/hardware_unresolvable_host.yaml")
bad_input(hardware_port 2 "hardware_port\\.yaml:9: hardware: lidar_udp: '0\\.0\\.0\\.0:70000' is not HOST:PORT"
  CMD "validate" "@IN@/scenario/hardware_port.yaml")
bad_input(hardware_source 2 "hardware_source\\.yaml:9: hardware: lidar_source = 'not an address!': not an IPv4 address"
  CMD "validate" "@IN@/scenario/hardware_source.yaml")
bad_input(stack_unknown_key 2 "stack_unknown_key\\.yaml:10: stack\\.planner: unknown key 'planner'"
  CMD "validate" "@IN@/scenario/stack_unknown_key.yaml")
bad_input(estimator_unknown_key 2 "estimator_unknown_key\\.yaml:13: stack\\.estimator\\.gain: unknown key 'gain'"
  CMD "validate" "@IN@/scenario/estimator_unknown_key.yaml")
bad_input(estimator_wrong_type 2 "estimator_wrong_type\\.yaml:13: stack\\.estimator\\.mhe\\.window_s: unknown key 'window_s'"
  CMD "validate" "@IN@/scenario/estimator_wrong_type.yaml")
bad_input(estimator_pose_error_nan 2 "estimator_pose_error_nan\\.yaml:11: stack\\.estimator\\.initial_pose_error\\.x_m: must be finite, got '\\.nan'"
  CMD "validate" "@IN@/scenario/estimator_pose_error_nan.yaml")
bad_input(estimator_pose_error_huge 2 "estimator_pose_error_huge\\.yaml:11: stack\\.estimator\\.initial_pose_error: \\(x_m, y_m\\) = \\(1e\\+09, 0\\) m"
  CMD "validate" "@IN@/scenario/estimator_pose_error_huge.yaml")
bad_input(calibration_missing 2 "calibration_missing\\.yaml:10: stack\\.calibration_file: cannot load the head calibration: .*/no_such_calibration\\.yaml: cannot open: no such file"
  CMD "validate" "@IN@/scenario/calibration_missing.yaml")
bad_input(calibration_directory 2 "calibration_directory\\.yaml:10: stack\\.calibration_file: cannot load the head calibration: .*/calibration: cannot open: is a directory"
  CMD "validate" "@IN@/scenario/calibration_directory.yaml")
bad_input(calibration_malformed 2 "calibration_malformed\\.yaml:10: stack\\.calibration_file: .*calibration/malformed\\.yaml:4: YAML syntax error"
  CMD "validate" "@IN@/scenario/calibration_malformed.yaml")
bad_input(calibration_nan 2 "calibration_nan\\.yaml:10: stack\\.calibration_file: .*calibration/nan\\.yaml:20: sensors\\[1\\]\\.rotation_rad\\[0\\]: must be finite, got '\\.nan'"
  CMD "validate" "@IN@/scenario/calibration_nan.yaml")
bad_input(calibration_two_sensors 2 "calibration_two_sensors\\.yaml:10: stack\\.calibration_file: .*calibration/two_sensors\\.yaml:3: sensors: expected a list of 3 values"
  CMD "validate" "@IN@/scenario/calibration_two_sensors.yaml")
bad_input(calibration_huge_rotation 2 "calibration_huge_rotation\\.yaml:10: stack\\.calibration_file: .*calibration/huge_rotation\\.yaml:19: sensors\\[1\\]: rotation_rad\\[1\\] = 1\\.57"
  CMD "validate" "@IN@/scenario/calibration_huge_rotation.yaml")
bad_input(mpc_unknown_key 2 "mpc_unknown_key\\.yaml:10: stack\\.mpc\\.horizn: unknown key 'horizn'"
  CMD "validate" "@IN@/scenario/mpc_unknown_key.yaml")
bad_input(localization_value 2 "localization_value\\.yaml:10: stack\\.localization: 'gps' is not one of: estimator, truth"
  CMD "validate" "@IN@/scenario/localization_value.yaml")
bad_input(storey_unknown 2 "storey_unknown\\.yaml:9: storey: no storey 'attic'"
  CMD "validate" "@IN@/scenario/storey_unknown.yaml")
bad_input(doors_unknown 2 "doors_unknown\\.yaml:9: doors: 'front_door' is no door"
  CMD "validate" "@IN@/scenario/doors_unknown.yaml")
bad_input(metrics_window_reversed 2 "metrics_window_reversed\\.yaml:10: metrics: dropout_windows_s: \\[20, 10\\] s"
  CMD "validate" "@IN@/scenario/metrics_window_reversed.yaml")

# --- --set overrides
bad_input(override_nan 2 "smoke\\.yaml:1: start\\.yaw_deg: must be finite, got '\\.nan'"
  CMD "run" "@IN@/scenario/../../../scenarios/smoke.yaml" "--no-render" "-q" "--out" "@GEN@/out" "--set" "start.yaw_deg=.nan")
bad_input(override_no_equals 2 "smoke\\.yaml: override 'noequals': expected dotted\\.key=value"
  CMD "run" "@IN@/scenario/../../../scenarios/smoke.yaml" "--no-render" "-q" "--out" "@GEN@/out" "--set" "noequals")
bad_input(override_not_yaml 2 "smoke\\.yaml: override 'start\\.x_m=\\[1,': the value is not YAML"
  CMD "run" "@IN@/scenario/../../../scenarios/smoke.yaml" "--no-render" "-q" "--out" "@GEN@/out" "--set" "start.x_m=[1,")
bad_input(override_into_scalar 2 "smoke\\.yaml: override 'name\\.sub=3': 'name' is not a mapping"
  CMD "run" "@IN@/scenario/../../../scenarios/smoke.yaml" "--no-render" "-q" "--out" "@GEN@/out" "--set" "name.sub=3")
bad_input(override_gt_rate 2 "smoke\\.yaml:1: record\\.ground_truth_rate_hz: 1e\\+09 Hz is above the physics rate"
  CMD "run" "@IN@/scenario/../../../scenarios/smoke.yaml" "--no-render" "-q" "--out" "@GEN@/out" "--set" "record.ground_truth_rate_hz=1e9")

# --- What validate refuses, run refuses the same way (validate runs every check that run would)
bad_input(run_calibration_missing 2 "calibration_missing\\.yaml:10: stack\\.calibration_file: cannot load the head calibration"
  CMD "run" "@IN@/scenario/calibration_missing.yaml" "--no-render" "-q" "--out" "@GEN@/out")
bad_input(run_record_gt_rate_1e9 2 "record_gt_rate_1e9\\.yaml:9: record\\.ground_truth_rate_hz: 1e\\+09 Hz"
  CMD "run" "@IN@/scenario/record_gt_rate_1e9.yaml" "--no-render" "-q" "--out" "@GEN@/out")
bad_input(run_as_built_offset_1e12 2 "as_built_offset_1e12\\.yaml:11: as_built\\.components\\[0\\]\\.offset_m: an offset of 1e\\+12 m"
  CMD "run" "@IN@/scenario/as_built_offset_1e12.yaml" "--no-render" "-q" "--out" "@GEN@/out")
bad_input(run_driver_v_1e6 2 "driver_v_1e6\\.yaml:8: driver\\[0\\]: v_mps = 1e\\+06"
  CMD "run" "@IN@/scenario/driver_v_1e6.yaml" "--no-render" "-q" "--out" "@GEN@/out")
bad_input(run_start_yaw_1e308 2 "start_yaw_1e308\\.yaml:6: start\\.yaw_deg: yaw_deg = 1e308"
  CMD "run" "@IN@/scenario/start_yaw_1e308.yaml" "--no-render" "-q" "--out" "@GEN@/out")
bad_input(run_hardware_unresolvable_host 2 "hardware_unresolvable_host\\.yaml:9: hardware: arm_cmd_udp: 'no-such-host\\.invalid:7501'"
  CMD "run" "@IN@/scenario/hardware_unresolvable_host.yaml" "--robot" "hardware" "--no-render" "-q" "--out" "@GEN@/out")

# --- Robot limits for the stack's and the simulator's own parameters
bad_input(mpc_base_speed_beyond_wheels 2 "smoke\\.yaml:1: stack\\.mpc\\.limits\\.base_speed_max_mps: 1e\\+06 is above what the wheels allow, 0\\.99"
  CMD "run" "@IN@/scenario/../../../scenarios/smoke.yaml" "--no-render" "-q" "--out" "@GEN@/out" "--set" "stack.mpc.limits.base_speed_max_mps=1e6")
bad_input(mpc_yaw_rate_beyond_wheels 2 "smoke\\.yaml:1: stack\\.mpc\\.limits\\.base_yaw_rate_max_radps: 1e\\+06 is above what the wheels allow"
  CMD "run" "@IN@/scenario/../../../scenarios/smoke.yaml" "--no-render" "-q" "--out" "@GEN@/out" "--set" "stack.mpc.limits.base_yaw_rate_max_radps=1e6")
bad_input(sim_settle_time_huge 2 "smoke\\.yaml:[0-9]+: sim: settle_time_s = 1000000000\\.0+: must be in \\[0\\.0+, 10\\.0+\\]"
  CMD "run" "@IN@/scenario/../../../scenarios/smoke.yaml" "--no-render" "-q" "--out" "@GEN@/out" "--set" "sim.settle_time_s=1e9")
bad_input(sim_offscreen_huge 2 "smoke\\.yaml(:[0-9]+)?: sim\\.physics: offscreen_width/height = 1000000 x 960: must be within 16\\.\\.8192 pixels"
  CMD "run" "@IN@/scenario/../../../scenarios/smoke.yaml" "--no-render" "-q" "--out" "@GEN@/out" "--set" "sim.physics.offscreen_width=1000000")

# --- Sites and meshes (waco site info)
bad_input(site_mesh_empty 2 "mesh_empty/site\\.yaml: mesh: .*mesh_empty/model\\.obj: cannot read building model: OBJ-file is too small"
  CMD "site" "info" "@IN@/site/mesh_empty/site.yaml")
bad_input(site_mesh_comments_only 2 "mesh_comments_only/site\\.yaml: mesh: .*model\\.obj: (building model has no triangles|cannot read building model: .*mNumMeshes is 0)"
  CMD "site" "info" "@IN@/site/mesh_comments_only/site.yaml")
bad_input(site_mesh_nan 2 "mesh_nan/site\\.yaml: mesh: .*model\\.obj: vertex 6 is not finite \\(nan"
  CMD "site" "info" "@IN@/site/mesh_nan/site.yaml")
bad_input(site_mesh_inf 2 "mesh_inf/site\\.yaml: mesh: .*model\\.obj: vertex 6 is not finite \\(.*inf"
  CMD "site" "info" "@IN@/site/mesh_inf/site.yaml")
bad_input(site_mesh_degenerate 2 "mesh_degenerate/site\\.yaml: mesh: .*model\\.obj: all 3 triangles are degenerate \\(zero area\\)"
  CMD "site" "info" "@IN@/site/mesh_degenerate/site.yaml")
bad_input(site_mesh_millimetres 2 "mesh_millimetres/site\\.yaml: mesh: .*model\\.obj.*spans more than 10 km. is it in millimetres"
  CMD "site" "info" "@IN@/site/mesh_millimetres/site.yaml")
bad_input(site_mesh_truncated 2 "mesh_truncated/site\\.yaml: mesh: .*model\\.obj: cannot read building model: OBJ: vertex index out of range"
  CMD "site" "info" "@IN@/site/mesh_truncated/site.yaml")
bad_input(site_mesh_face_index 2 "mesh_face_index/site\\.yaml: mesh: .*model\\.obj: cannot read building model: OBJ: Invalid face index"
  CMD "site" "info" "@IN@/site/mesh_face_index/site.yaml")
bad_input(site_mesh_not_a_mesh 2 "mesh_not_a_mesh/site\\.yaml: mesh: .*model\\.obj: (building model has no triangles|cannot read building model: .*mNumMeshes is 0)"
  CMD "site" "info" "@IN@/site/mesh_not_a_mesh/site.yaml")
bad_input(site_mesh_png_as_obj 2 "mesh_png_as_obj/site\\.yaml: mesh: .*model\\.obj: (building model has no triangles|cannot read building model: .*mNumMeshes is 0)"
  CMD "site" "info" "@IN@/site/mesh_png_as_obj/site.yaml")
bad_input(site_stl_truncated 2 "stl_truncated/site\\.yaml: mesh: .*model\\.stl: cannot read building model: Failed to determine STL storage"
  CMD "site" "info" "@IN@/site/stl_truncated/site.yaml")
bad_input(site_stl_ascii_broken 2 "stl_ascii_broken/site\\.yaml: mesh: .*model\\.stl: cannot read building model: STL: Invalid number of vertices"
  CMD "site" "info" "@IN@/site/stl_ascii_broken/site.yaml")
bad_input(site_ply_truncated 2 "ply_truncated/site\\.yaml: mesh: .*model\\.ply: building model has no triangles"
  CMD "site" "info" "@IN@/site/ply_truncated/site.yaml")
bad_input(site_gltf_malformed 2 "gltf_malformed/site\\.yaml: mesh: .*model\\.gltf: cannot read building model"
  CMD "site" "info" "@IN@/site/gltf_malformed/site.yaml")
bad_input(site_gltf_no_buffers 2 "gltf_no_buffers/site\\.yaml: mesh: .*model\\.gltf: cannot read building model: GLTF: Missing section \\\"accessors\\\""
  CMD "site" "info" "@IN@/site/gltf_no_buffers/site.yaml")
bad_input(site_ifc_garbage 2 "ifc_garbage/site\\.yaml: mesh: .*model\\.ifc: cannot read (building model: IFC: Unrecognized file schema|the IFC elements.* expected .* got .is not STEP.)"
  CMD "site" "info" "@IN@/site/ifc_garbage/site.yaml")
bad_input(site_mesh_unknown_format 2 "mesh_unknown_format/site\\.yaml: mesh: .*model\\.xyz: cannot read building model: No suitable reader"
  CMD "site" "info" "@IN@/site/mesh_unknown_format/site.yaml")
bad_input(site_mesh_missing 2 "mesh_missing/site\\.yaml: mesh: .*no_such_model\\.obj: cannot open: no such file"
  CMD "site" "info" "@IN@/site/mesh_missing/site.yaml")
bad_input(site_mesh_directory 2 "mesh_directory/site\\.yaml: mesh: .*mesh_directory: cannot open: is a directory"
  CMD "site" "info" "@IN@/site/mesh_directory/site.yaml")
bad_input(site_mesh_dev_zero 2 "mesh_dev_zero/site\\.yaml: mesh: /dev/zero: cannot open: is a character device"
  CMD "site" "info" "@IN@/site/mesh_dev_zero/site.yaml")
bad_input(site_unknown_key 2 "site_unknown_key/site\\.yaml:4: meshes: unknown key 'meshes'"
  CMD "site" "info" "@IN@/site/site_unknown_key/site.yaml")
bad_input(site_no_mesh 2 "site_no_mesh/site\\.yaml:3: mesh: the site must name its building model mesh"
  CMD "site" "info" "@IN@/site/site_no_mesh/site.yaml")
bad_input(site_reference_unknown_component 2 "site_reference_unknown_component/site\\.yaml:5: reference_points\\.A\\.component: no component 'wall_Q'"
  CMD "site" "info" "@IN@/site/site_reference_unknown_component/site.yaml")
bad_input(site_reference_nan 2 "site_reference_nan/site\\.yaml:5: reference_points\\.A\\.point_m\\[0\\]: must be finite, got '\\.nan'"
  CMD "site" "info" "@IN@/site/site_reference_nan/site.yaml")
bad_input(site_reference_normal_zero 2 "site_reference_normal_zero/site\\.yaml:5: reference_points\\.A: normal must be a unit vector"
  CMD "site" "info" "@IN@/site/site_reference_normal_zero/site.yaml")
bad_input(site_material_unknown 2 "site_material_unknown/site\\.yaml:5: component_materials\\.floor: unknown material 'cheese'"
  CMD "site" "info" "@IN@/site/site_material_unknown/site.yaml")
bad_input(site_up_axis 2 "site_up_axis/site\\.yaml:4: mesh_up_axis: must be auto, y or z, got 'x'"
  CMD "site" "info" "@IN@/site/site_up_axis/site.yaml")
bad_input(site_materials_wrong_type 2 "site_materials_wrong_type/site\\.yaml:4: materials: expected a mapping, got \\[concrete, brick\\]"
  CMD "site" "info" "@IN@/site/site_materials_wrong_type/site.yaml")

# --- Sites and meshes generated at test time, and broken sites through validate
bad_input(site_mesh_fifo 2 "site\\.yaml: mesh: .*model\\.obj: cannot open: is a named pipe \\(FIFO\\)"
  SETUP "fifo model.obj" "text site.yaml name: fifo\\nmesh: model.obj\\n"
  CMD "site" "info" "@GEN@/site.yaml")
bad_input(site_mesh_huge 2 "site\\.yaml: mesh: .*model\\.obj: cannot open: .*(larger|limit|GiB|bytes)"
  SETUP "sparse model.obj 1100000000" "text site.yaml name: huge\\nmesh: model.obj\\n"
  CMD "site" "info" "@GEN@/site.yaml")
bad_input(site_mesh_binary 2 "site\\.yaml: mesh: .*model\\.obj: (building model has no triangles|cannot read building model)"
  SETUP "bytes model.obj 65536 11" "text site.yaml name: binary\\nmesh: model.obj\\n"
  CMD "site" "info" "@GEN@/site.yaml")
bad_input(site_file_binary 2 "site\\.yaml:[0-9]+: byte [0-9]+ is NUL"
  SETUP "bytes site.yaml 2048 13"
  CMD "site" "info" "@GEN@/site.yaml")
bad_input(site_file_fifo 2 "site\\.yaml: cannot open: is a named pipe \\(FIFO\\)"
  SETUP "fifo site.yaml"
  CMD "site" "info" "@GEN@/site.yaml")
bad_input(site_file_directory 2 "site: File is actually a directory: .*bad_inputs/site"
  CMD "site" "info" "@IN@/site")
bad_input(validate_site_mesh_nan 2 "scenario\\.yaml:[0-9]+: site: cannot load site: .*mesh_nan/model\\.obj: vertex 6 is not finite"
  SETUP "text scenario.yaml name: mesh_nan\\nsite: @IN@/site/mesh_nan/site.yaml\\nduration_s: 0.5\\nstart: {x_m: 5, y_m: 5}\\n"
  CMD "validate" "@GEN@/scenario.yaml")
bad_input(validate_site_reference_far 2 "site_reference_far/scenario\\.yaml:[0-9]+: tasks\\[0\\]: task 'dot': position \\(1000\\.000, 1\\.000, 0\\.000\\) is [0-9]+ m from the nearest face of 'floor'"
  CMD "validate" "@IN@/site/site_reference_far/scenario.yaml")
bad_input(validate_site_millimetres 2 "scenario\\.yaml:2: site: cannot load site: .*mesh_millimetres/model\\.obj: model spans more than 10 km. is it in millimetres"
  SETUP "text scenario.yaml name: mm\\nsite: @IN@/site/mesh_millimetres/site.yaml\\nduration_s: 0.5\\nstart: {x_m: 5000, y_m: 5000}\\n"
  CMD "validate" "@GEN@/scenario.yaml")

# --- The robot model: a data root (WACO_DATA_DIR) with a broken URDF
bad_input(urdf_broken_chain 1 "parent link \\[arm_link_two\\] of joint \\[j3\\] not found"
  SETUP "datadir @IN@/urdf/broken_chain.urdf"
  ENV "WACO_DATA_DIR=@GEN@/data"
  CMD "validate" "@IN@/../../scenarios/smoke.yaml")
bad_input(urdf_missing_joint 1 "Two root links found: \\[arm_link_4\\] and \\[base_link\\]"
  SETUP "datadir @IN@/urdf/missing_joint.urdf"
  ENV "WACO_DATA_DIR=@GEN@/data"
  CMD "validate" "@IN@/../../scenarios/smoke.yaml")
bad_input(urdf_malformed_xml 1 "data/robot_models/waco/waco\\.urdf: not a valid URDF"
  SETUP "datadir @IN@/urdf/malformed_xml.urdf"
  ENV "WACO_DATA_DIR=@GEN@/data"
  CMD "validate" "@IN@/../../scenarios/smoke.yaml")
bad_input(urdf_not_xml 1 "data/robot_models/waco/waco\\.urdf: not a valid URDF"
  SETUP "datadir @IN@/urdf/not_xml.urdf"
  ENV "WACO_DATA_DIR=@GEN@/data"
  CMD "validate" "@IN@/../../scenarios/smoke.yaml")
bad_input(urdf_nan_origin 1 "Unable to parse component \\[nan\\] to a double"
  SETUP "datadir @IN@/urdf/nan_origin.urdf"
  ENV "WACO_DATA_DIR=@GEN@/data"
  CMD "validate" "@IN@/../../scenarios/smoke.yaml")
bad_input(urdf_zero_axis 1 "data/robot_models/waco/waco\\.urdf: joint 'j2' has a zero axis"
  SETUP "datadir @IN@/urdf/zero_axis.urdf"
  ENV "WACO_DATA_DIR=@GEN@/data"
  CMD "validate" "@IN@/../../scenarios/smoke.yaml")
bad_input(urdf_wheel_missing 1 "data/robot_models/waco/waco\\.urdf: no joint 'wheel_rear_right'"
  SETUP "datadir @IN@/urdf/wheel_missing.urdf"
  ENV "WACO_DATA_DIR=@GEN@/data"
  CMD "validate" "@IN@/../../scenarios/smoke.yaml")
bad_input(urdf_limits_reversed 1 "data/robot_models/waco/waco\\.urdf: joint 'j2' has lower limit > upper limit"
  SETUP "datadir @IN@/urdf/limits_reversed.urdf"
  ENV "WACO_DATA_DIR=@GEN@/data"
  CMD "validate" "@IN@/../../scenarios/smoke.yaml")
bad_input(urdf_cycle 1 "data/robot_models/waco/waco\\.urdf: the tree's root link is 'arm_base', not 'base_link'"
  SETUP "datadir @IN@/urdf/cycle.urdf"
  ENV "WACO_DATA_DIR=@GEN@/data"
  CMD "validate" "@IN@/../../scenarios/smoke.yaml")
bad_input(urdf_directory 1 "WACO_DATA_DIR = '.*' holds no robot_models/waco/waco\\.urdf"
  SETUP "mkdir data/robot_models/waco/waco.urdf"
  ENV "WACO_DATA_DIR=@GEN@/data"
  CMD "validate" "@IN@/../../scenarios/smoke.yaml")

# --- waco check: corrupted results.json and references
bad_input(check_results_malformed 1 "check/results_malformed\\.json: not valid JSON: .*line 1, column 28"
  CMD "check" "@IN@/check/results_malformed.json" "-r" "@IN@/../data/check/fails.json")
bad_input(check_results_truncated 1 "check/results_truncated\\.json: not valid JSON: .*line [0-9]+"
  CMD "check" "@IN@/check/results_truncated.json" "-r" "@IN@/../data/check/fails.json")
bad_input(check_results_not_object 1 "check/results_not_object\\.json: not a JSON object .*but a array"
  CMD "check" "@IN@/check/results_not_object.json" "-r" "@IN@/../data/check/fails.json")
bad_input(check_results_nan_literal 1 "check/results_nan_literal\\.json: not valid JSON: .*line 1"
  CMD "check" "@IN@/check/results_nan_literal.json" "-r" "@IN@/../data/check/fails.json")
bad_input(check_results_binary 1 "results\\.json: not valid JSON"
  SETUP "bytes results.json 4096 17"
  CMD "check" "@GEN@/results.json" "-r" "@IN@/../data/check/fails.json")
bad_input(check_results_empty 1 "results\\.json: not valid JSON"
  SETUP "sparse results.json 0"
  CMD "check" "@GEN@/results.json" "-r" "@IN@/../data/check/fails.json")
bad_input(check_results_huge 1 "results\\.json: cannot open: .*(larger|limit|MiB|bytes)"
  SETUP "sparse results.json 70000000"
  CMD "check" "@GEN@/results.json" "-r" "@IN@/../data/check/fails.json")
bad_input(check_results_fifo 1 "results\\.json: cannot open: is a named pipe \\(FIFO\\)"
  SETUP "fifo results.json"
  CMD "check" "@GEN@/results.json" "-r" "@IN@/../data/check/fails.json")
bad_input(check_results_dev_zero 1 "/dev/zero: cannot open: is a character device"
  CMD "check" "/dev/zero" "-r" "@IN@/../data/check/fails.json")
bad_input(check_results_directory 2 "results: File is actually a directory"
  CMD "check" "@IN@/check" "-r" "@IN@/../data/check/fails.json")
bad_input(check_results_deep 1 "results\\.json: line 1, byte 128: JSON nested deeper than 128 levels"
  SETUP "deepjson results.json 100000"
  CMD "check" "@GEN@/results.json" "-r" "@IN@/../data/check/fails.json")
bad_input(check_reference_malformed 2 "configuration error: .*check/reference_malformed\\.json: not valid JSON: .*line 1, column 50"
  CMD "check" "@IN@/../data/check/results.json" "-r" "@IN@/check/reference_malformed.json")
bad_input(check_reference_no_checks 2 "check/reference_no_checks\\.json: the reference has no non-empty 'checks' list"
  CMD "check" "@IN@/../data/check/results.json" "-r" "@IN@/check/reference_no_checks.json")
bad_input(check_reference_path_not_string 2 "check/reference_path_not_string\\.json: checks\\[0\\]: no string 'path'"
  CMD "check" "@IN@/../data/check/results.json" "-r" "@IN@/check/reference_path_not_string.json")
bad_input(check_reference_min_string 2 "check/reference_min_string\\.json: checks\\[0\\] \\(status\\): 'min' = \\\"x\\\" is not a finite number"
  CMD "check" "@IN@/../data/check/results.json" "-r" "@IN@/check/reference_min_string.json")
bad_input(check_reference_tol_without_value 2 "check/reference_tol_without_value\\.json: checks\\[0\\] \\(value\\): the check has no condition"
  CMD "check" "@IN@/../data/check/results.json" "-r" "@IN@/check/reference_tol_without_value.json")
bad_input(check_reference_unknown_key 2 "check/reference_unknown_key\\.json: checks\\[0\\] \\(value\\): .*'maximum'"
  CMD "check" "@IN@/../data/check/results.json" "-r" "@IN@/check/reference_unknown_key.json")
bad_input(check_reference_list 2 "check/reference_list\\.json: the reference has no non-empty 'checks' list"
  CMD "check" "@IN@/../data/check/results.json" "-r" "@IN@/check/reference_list.json")
bad_input(check_reference_binary 2 "configuration error: .*reference\\.json: not valid JSON"
  SETUP "bytes reference.json 4096 19"
  CMD "check" "@IN@/../data/check/results.json" "-r" "@GEN@/reference.json")
bad_input(check_reference_fifo 2 "configuration error: .*reference\\.json: cannot open: is a named pipe \\(FIFO\\)"
  SETUP "fifo reference.json"
  CMD "check" "@IN@/../data/check/results.json" "-r" "@GEN@/reference.json")
bad_input(check_reference_deep 2 "configuration error: .*reference\\.json: line 1, byte 128: JSON nested deeper than 128 levels"
  SETUP "deepjson reference.json 100000"
  CMD "check" "@IN@/../data/check/results.json" "-r" "@GEN@/reference.json")
bad_input(check_reference_path_bad_index 2 "check/reference_path_bad_index\\.json: checks\\[0\\] \\(nested\\.list\\[x\\]\\): 'path': '\\[x\\]' at byte 11 is not an index"
  CMD "check" "@IN@/../data/check/results.json" "-r" "@IN@/check/reference_path_bad_index.json")
bad_input(check_reference_path_unclosed 2 "check/reference_path_unclosed\\.json: checks\\[0\\] .*'path': '\\[' at byte 11 is never closed"
  CMD "check" "@IN@/../data/check/results.json" "-r" "@IN@/check/reference_path_unclosed.json")
bad_input(check_reference_path_empty 2 "check/reference_path_empty\\.json: checks\\[0\\] \\(\\): 'path': an empty path"
  CMD "check" "@IN@/../data/check/results.json" "-r" "@IN@/check/reference_path_empty.json")
bad_input(check_reference_path_huge_index 2 "check/reference_path_huge_index\\.json: checks\\[0\\] .*'\\[99999999999999999999\\]' at byte 11 is not an index"
  CMD "check" "@IN@/../data/check/results.json" "-r" "@IN@/check/reference_path_huge_index.json")
bad_input(check_reference_number_overflow 2 "check/reference_number_overflow\\.json: not valid JSON: .*number overflow parsing '1e400'"
  CMD "check" "@IN@/../data/check/results.json" "-r" "@IN@/check/reference_number_overflow.json")
bad_input(check_reference_missing 2 "--reference: File does not exist: /no/such/reference\\.json"
  CMD "check" "@IN@/../data/check/results.json" "-r" "/no/such/reference.json")

# --- waco report: corrupted results.json
bad_input(report_results_missing 1 "run/results\\.json: cannot open: no such file"
  SETUP "mkdir run"
  CMD "report" "@GEN@/run")
bad_input(report_results_malformed 1 "run/results\\.json: not valid JSON: .*line 1"
  SETUP "mkdir run" "copy @IN@/check/results_malformed.json run/results.json"
  CMD "report" "@GEN@/run")
bad_input(report_results_wrong_types 1 "run/results\\.json: field 'tasks': expected an array, got object"
  SETUP "mkdir run" "copy @IN@/report/wrong_types.json run/results.json"
  CMD "report" "@GEN@/run")
bad_input(report_results_deep 1 "run/results\\.json: line 1, byte 128: JSON nested deeper than 128 levels"
  SETUP "mkdir run" "deepjson run/results.json 100000"
  CMD "report" "@GEN@/run")
bad_input(report_results_fifo 1 "run/results\\.json: cannot open: is a named pipe \\(FIFO\\)"
  SETUP "mkdir run" "fifo run/results.json"
  CMD "report" "@GEN@/run")
bad_input(report_results_directory 1 "run/results\\.json: cannot open: is a directory"
  SETUP "mkdir run" "mkdir run/results.json"
  CMD "report" "@GEN@/run")
bad_input(report_dir_is_file 2 "dir: Directory is actually a file: .*bad_inputs/report/wrong_types\\.json"
  CMD "report" "@IN@/report/wrong_types.json")

# --- waco bench: argument errors (durations positive, finite, at most an hour)
bad_input(bench_sim_seconds_negative 2 "--sim-seconds: '-1' is not a duration in \\(0, 3600\\] s"
  CMD "bench" "sim" "--json" "--sim-seconds" "-1")
bad_input(bench_sim_seconds_zero 2 "--sim-seconds: '0' is not a duration in \\(0, 3600\\] s"
  CMD "bench" "sim" "--json" "--sim-seconds" "0")
bad_input(bench_sim_seconds_nan 2 "--sim-seconds: 'nan' is not a duration in \\(0, 3600\\] s"
  CMD "bench" "sim" "--json" "--sim-seconds" "nan")
bad_input(bench_sim_seconds_inf 2 "--sim-seconds: 'inf' is not a duration in \\(0, 3600\\] s"
  CMD "bench" "sim" "--json" "--sim-seconds" "inf")
bad_input(bench_sim_seconds_huge 2 "--sim-seconds: '1e12' is not a duration in \\(0, 3600\\] s"
  CMD "bench" "sim" "--json" "--sim-seconds" "1e12")
bad_input(bench_sim_seconds_text 2 "--sim-seconds: 'abc' is not a duration"
  CMD "bench" "sim" "--json" "--sim-seconds" "abc")
bad_input(bench_mpc_seconds_negative 2 "--sim-seconds: '-3' is not a duration"
  CMD "bench" "mpc" "--json" "--sim-seconds" "-3")
bad_input(bench_hal_seconds_nan 2 "--sim-seconds: 'nan' is not a duration"
  CMD "bench" "hal" "--json" "--sim-seconds" "nan")
bad_input(bench_localization_seconds_inf 2 "--sim-seconds: 'inf' is not a duration"
  CMD "bench" "localization" "--json" "--sim-seconds" "inf")
bad_input(bench_hil_seconds_negative 2 "--sim-seconds: '-0\\.5' is not a duration"
  CMD "bench" "hil" "--json" "--sim-seconds" "-0.5")
bad_input(bench_planning_queries_zero 2 "--queries: Value 0 not in range 1 to 1000"
  CMD "bench" "planning" "--json" "--queries" "0")
bad_input(bench_planning_queries_huge 2 "--queries: Value 1000000 not in range 1 to 1000"
  CMD "bench" "planning" "--json" "--queries" "1000000")
bad_input(bench_mpc_ipopt_negative 2 "--ipopt-samples: Value -1 not in range 0 to 100"
  CMD "bench" "mpc" "--json" "--ipopt-samples" "-1")
bad_input(bench_unknown_what 2 "what: warp not in \\{"
  CMD "bench" "warp" "--json")

# --- waco run and export-mjcf: --out and other arguments
bad_input(run_out_is_file 2 "--out .*/afile: .*not a folder"
  SETUP "text afile not a folder\\n"
  CMD "run" "@IN@/scenario/../../../scenarios/smoke.yaml" "--no-render" "-q" "--out" "@GEN@/afile")
bad_input(run_out_under_file 2 "--out .*/afile/sub: .*Not a directory"
  SETUP "text afile not a folder\\n"
  CMD "run" "@IN@/scenario/../../../scenarios/smoke.yaml" "--no-render" "-q" "--out" "@GEN@/afile/sub")
bad_input(run_out_unwritable 2 "--out /proc/waco_bad_input: cannot write beside it"
  CMD "run" "@IN@/scenario/../../../scenarios/smoke.yaml" "--no-render" "-q" "--out" "/proc/waco_bad_input")
bad_input(run_out_empty 2 "--out: 1 required .* missing"
  CMD "run" "@IN@/scenario/../../../scenarios/smoke.yaml" "--no-render" "-q" "--out=")
bad_input(run_unknown_robot 2 "--robot: Check submarine value"
  CMD "run" "@IN@/scenario/../../../scenarios/smoke.yaml" "--no-render" "-q" "--out" "@GEN@/out" "--robot" "submarine")
bad_input(run_seed_negative 2 "--seed: '-1' is not a seed"
  CMD "run" "@IN@/scenario/../../../scenarios/smoke.yaml" "--no-render" "-q" "--out" "@GEN@/out" "--seed" "-1")
bad_input(run_seed_text 2 "--seed"
  CMD "run" "@IN@/scenario/../../../scenarios/smoke.yaml" "--no-render" "-q" "--out" "@GEN@/out" "--seed" "abc")
bad_input(run_crash_at_nan 2 "--hil-crash-at: 'nan'"
  CMD "run" "@IN@/scenario/../../../scenarios/smoke.yaml" "--no-render" "-q" "--out" "@GEN@/out" "--hil-crash-at" "nan")
bad_input(export_mjcf_to_directory 2 "--out: .*(directory|folder)"
  CMD "export-mjcf" "@IN@/scenario/../../../scenarios/smoke.yaml" "-o" "@IN@")

# --- A start pose inside the world, files a model may not read (the lead's part of issue #23)
bad_input(start_in_wall 2 "start_in_wall\\.yaml: start: the pose \\(3\\.000, 0\\.050\\) m, heading 0\\.0 deg, puts the robot's base_link into the world's w_wall_A.*mm deep"
  CMD "validate" "@IN@/scenario/start_in_wall.yaml")
bad_input(start_in_column_validate 2 "start_in_column\\.yaml: start: the pose \\(4\\.600, 7\\.400\\) m.* into the world's w_column_1"
  CMD "validate" "@IN@/scenario/start_in_column.yaml")
bad_input(start_in_column_run 2 "start_in_column\\.yaml: start: the pose \\(4\\.600, 7\\.400\\) m.* into the world's w_column_1"
  CMD "run" "@IN@/scenario/start_in_column.yaml" "--no-render" "-q" "--out" "@GEN@/out")
bad_input(site_obj_mtllib_outside 2 "obj_mtllib_outside/site\\.yaml: mesh: .*model\\.obj: the model refers to a file it may not read: .*etc/passwd: outside the model's folder"
  CMD "site" "info" "@IN@/site/obj_mtllib_outside/site.yaml")
bad_input(site_gltf_buffer_outside 2 "gltf_buffer_outside/site\\.yaml: mesh: .*model\\.gltf: the model refers to a file it may not read: .*outside\\.bin: outside the model's folder"
  CMD "site" "info" "@IN@/site/gltf_buffer_outside/site.yaml")
bad_input(run_out_not_a_run_folder 2 "--out .*/bad_inputs/scenario: is a folder that holds no waco run .*refusing to replace it"
  CMD "run" "@IN@/../../scenarios/smoke.yaml" "--no-render" "-q" "--out" "@IN@/scenario")
bad_input(resume_without_journal 2 "--resume: no task journal in .*out\\.partial/task_journal\\.jsonl .* nothing to resume"
  CMD "run" "@IN@/../../scenarios/e2e_short.yaml" "--no-render" "-q" "--resume" "--out" "@GEN@/out")
