# waco tune's tests (docs/tuning.md).
# test_tune: the loader and its errors, the normalized <-> real mapping,
# list-index overrides, the objective and its penalties, the store and resume,
# and the search end to end through a synthetic backend (no simulator).
waco_test(test_tune
  SOURCES tune/tune_test.cpp
  DEPS waco_tune)
# tune.smoke_local: `waco tune tuning/smoke.yaml --backend local --json` end to
# end (real `waco run` processes), then `--resume`, which must start no run and
# give the same best objective.
add_test(NAME tune.smoke_local
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tune/smoke_local.sh $<TARGET_FILE:waco> ${WACO_SOURCE_DIR}
          ${CMAKE_BINARY_DIR}/test_out/tune_smoke_local)
set_tests_properties(tune.smoke_local PROPERTIES TIMEOUT 600)

# ---- Slurm backend (the Slurm engineer's block: keep it at the end of this file) ----
# SlurmBackend against a real single-node Slurm that each test brings up in a
# fresh temporary folder and takes down (scripts/slurm-local.sh); docs/tuning.md,
# "On a Slurm cluster". Needs slurm-wlm and munge (scripts/deps.txt).
waco_test(test_tune_slurm
  SOURCES tune/slurm_backend_test.cpp
  DEPS waco_tune
  TIMEOUT 300)
target_compile_definitions(test_tune_slurm PRIVATE WACO_EXE="$<TARGET_FILE:waco>")
add_dependencies(test_tune_slurm waco)
# The tiny tuning on both backends: equal best objective, evaluations and runs.
add_test(NAME tune.slurm_matches_local
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tune/slurm_matches_local.sh $<TARGET_FILE:waco> ${WACO_SOURCE_DIR}
          ${CMAKE_BINARY_DIR}/test_out/slurm_matches_local)
set_tests_properties(tune.slurm_matches_local PROPERTIES TIMEOUT 900)
