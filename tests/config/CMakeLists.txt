# config/: the swarm file (the strict reader is also exercised by the world
# file's tests in tests/physics).
sblimp_add_gtest(NAME config_swarm_config_test SOURCES swarm_config_test.cpp LIBS sblimp::config)
target_compile_definitions(config_swarm_config_test PRIVATE
  SBLIMP_DEPLOY_DIR="${PROJECT_SOURCE_DIR}/deploy")

# The loaders' libFuzzer targets with a replay main, so every build (and the
# ASan preset) runs their properties on the corpus: the shipped files,
# hand-made broken ones (fuzz/corpus) and seeded mutations of each;
# tests/config/fuzz builds them with libFuzzer (.ci/run fuzzes for a bounded
# time).
set(fuzz_corpus ${CMAKE_CURRENT_SOURCE_DIR}/fuzz/corpus)
# Mutations per seed: a few seconds in release; a fifth under the sanitizers,
# whose allocator makes each YAML parse some 30x slower.
if(SBLIMP_SANITIZE)
  set(swarm_mutations 60)
  set(world_mutations 200)
else()
  set(swarm_mutations 300)
  set(world_mutations 1000)
endif()
add_executable(config_swarm_fuzz_replay swarm_config_fuzz.cpp config_fuzz_replay.cpp)
target_link_libraries(config_swarm_fuzz_replay PRIVATE sblimp::config sblimp::physics
  sblimp_warnings)
add_test(NAME config_swarm_fuzz_replay
         COMMAND config_swarm_fuzz_replay swarm ${swarm_mutations} ${PROJECT_SOURCE_DIR}/deploy/swarms
                 ${PROJECT_SOURCE_DIR}/tests/scenarios ${PROJECT_SOURCE_DIR}/tests/bridge/node
                 ${PROJECT_SOURCE_DIR}/tests/bridge/natnet/swarms
                 ${PROJECT_SOURCE_DIR}/tests/physics/sim/misfit ${fuzz_corpus}/swarm)
add_executable(config_world_fuzz_replay world_config_fuzz.cpp config_fuzz_replay.cpp)
target_link_libraries(config_world_fuzz_replay PRIVATE sblimp::physics sblimp_warnings)
add_test(NAME config_world_fuzz_replay
         COMMAND config_world_fuzz_replay world ${world_mutations} ${PROJECT_SOURCE_DIR}/deploy/worlds
                 ${fuzz_corpus}/world)
set_tests_properties(config_swarm_fuzz_replay config_world_fuzz_replay PROPERTIES LABELS unit)
