# Soak test of the Monte-Carlo batch (issue 15, docs/reliability.md "Soak test"): a 200-run
# batch of scenarios/paper-1.yaml made clean, with random SIGKILLs and resumes, and in random
# shards (some killed) merged back; it must end byte-identical to the clean batch with nothing
# left in a temporary state. About 4-5 min on 2 loaded cores, so label soak only: the ordinary run
# leaves it out (tools/quickstart.sh test passes -LE 'slurm|soak'); run it with ctest -L soak.
# SOAK_RUNS=20 in the environment makes a quick version (soak_test.py lists the knobs).
if(NOT TARGET shapetrack)
  return()
endif()
add_test(NAME soak_mc_kill_resume_shards
  COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/soak_test.py $<TARGET_FILE:shapetrack> ${PROJECT_SOURCE_DIR})
set_tests_properties(soak_mc_kill_resume_shards PROPERTIES LABELS soak TIMEOUT 2400 RUN_SERIAL TRUE)
