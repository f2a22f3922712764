# Monte-Carlo on a real Slurm (docs/montecarlo.md, "Slurm job array"): run_slurm_test.sh starts
# a one-node Slurm (Debian's slurm-wlm) in a scratch folder and runs the doc's job array, a
# cancelled and requeued task, and the merge, against the unsharded batch byte for byte.
# Label slurm only: the ordinary run leaves it out (tools/quickstart.sh test passes -LE slurm;
# .ci/run runs ctest -L slurm in its own stage). Skipped (exit 77) without slurm-wlm or root.
if(NOT TARGET shapetrack)
  return()
endif()
add_test(NAME slurm_mc_job_array
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/run_slurm_test.sh $<TARGET_FILE_DIR:shapetrack> ${PROJECT_SOURCE_DIR})
set_tests_properties(slurm_mc_job_array PROPERTIES LABELS slurm SKIP_RETURN_CODE 77 TIMEOUT 300
  RUN_SERIAL TRUE)
