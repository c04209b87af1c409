# physics/: the Bullet world against core's model, contacts, determinism;
# the sensor models and their random streams, the wind.
foreach(unit obstacles world contact sensors wind simulation)
  sblimp_add_gtest(NAME physics_${unit}_test SOURCES ${unit}_test.cpp LIBS sblimp::physics)
endforeach()

# The world file: example worlds and every kind of mistake.
sblimp_add_gtest(NAME physics_world_config_test SOURCES world_config_test.cpp LIBS sblimp::physics)
target_compile_definitions(physics_world_config_test PRIVATE
  SBLIMP_WORLDS_DIR="${PROJECT_SOURCE_DIR}/deploy/worlds")

# sblimp-sim end to end over DDS (processes, own domain): lockstep
# determinism with three responder processes, a killed agent counted as
# missed ticks, bad files exit 2.
if(SBLIMP_WITH_DDS)
  # What sblimp-sim writes per tick and how it starts, in process (domains 105, 106, 109).
  sblimp_add_gtest(NAME physics_sim_node_test SOURCES sim/sim_node_test.cpp
    LIBS sblimp::sim sblimp::config LABELS "unit;dds" DDS_DOMAIN 105)
  target_compile_definitions(physics_sim_node_test PRIVATE
    SBLIMP_SWARMS_DIR="${PROJECT_SOURCE_DIR}/deploy/swarms")
  # One world per domain, the world's side, in process (domains 107-108).
  sblimp_add_gtest(NAME physics_world_guard_test SOURCES sim/world_guard_test.cpp
    LIBS sblimp::sim LABELS "unit;dds" DDS_DOMAIN 107)

  add_test(NAME physics_sim_lockstep
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sim/lockstep_test.sh ${PROJECT_BINARY_DIR}
                   ${PROJECT_SOURCE_DIR} 100)
  set_tests_properties(physics_sim_lockstep PROPERTIES LABELS "dds;scenario" TIMEOUT 600 RUN_SERIAL TRUE
    ENVIRONMENT "CYCLONEDDS_URI=${SBLIMP_LOOPBACK_URI}")

  # Real time needs the wall clock: label "realtime", a skip (77) when the
  # machine is too busy for it (tests/support/cpu_share.h).
  add_test(NAME physics_sim_realtime
           COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/sim/realtime_test.sh ${PROJECT_BINARY_DIR}
                   ${PROJECT_SOURCE_DIR} 101)
  set_tests_properties(physics_sim_realtime PROPERTIES LABELS "dds;realtime" TIMEOUT 120
    RUN_SERIAL TRUE SKIP_RETURN_CODE 77 ENVIRONMENT "CYCLONEDDS_URI=${SBLIMP_LOOPBACK_URI}")
endif()

# The swarm against its world: every shipped swarm fits; each bad start is
# refused at its line.
sblimp_add_gtest(NAME physics_swarm_check_test SOURCES swarm_check_test.cpp LIBS sblimp::physics)
target_compile_definitions(physics_swarm_check_test PRIVATE SBLIMP_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# sblimp-sim refuses a swarm that does not fit its world: exit 2, the
# message at the start's line and column, before any DDS.
if(SBLIMP_WITH_DDS)
  set(expect_exit ${PROJECT_SOURCE_DIR}/tests/bridge/crtp/expect_exit.cmake)
  set(misfit ${CMAKE_CURRENT_SOURCE_DIR}/sim/misfit)
  function(sim_refuses name file regex)
    add_test(NAME physics_sim_refuses.${name}
             COMMAND ${CMAKE_COMMAND} "-DCMD=$<TARGET_FILE:sblimp-sim>|--swarm|${misfit}/${file}|--domain|197|--duration|1"
                     -DEXPECT=2 "-DSTDERR_REGEX=${regex}" -P ${expect_exit})
    set_tests_properties(physics_sim_refuses.${name} PROPERTIES LABELS unit)
  endfunction()
  sim_refuses(overlapping_starts overlapping_starts.yaml
    "^sblimp-sim: .*overlapping_starts.yaml:9:20: vehicles\\[1\\]\\.start\\.p_W_m: its balloon .* is not clear of vehicle 1's")
  sim_refuses(outside_room outside_room.yaml
    "outside_room.yaml:7:20: vehicles\\[0\\]\\.start\\.p_W_m: x = 9999 m is outside \\[-5, 5\\] m: outside the room of world room")
endif()
