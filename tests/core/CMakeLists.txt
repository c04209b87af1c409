# One test executable per core unit, each linking only sblimp_core.
foreach(unit params allocation planar_model planar_flight planar_sweep rigid_body_model controller trajectory supervisor input_clock writer_sequences onboard)
  sblimp_add_gtest(NAME core_${unit}_test SOURCES ${unit}_test.cpp
                   LIBS sblimp::core sblimp_test_allocation_counter)
endforeach()

# The paper's three studies flown in full (release build only: see the file).
sblimp_add_gtest(NAME core_paper_study_test SOURCES paper_study_test.cpp LIBS sblimp::core LABELS paper)

# The estimator and the flight computer are checked against truth from
# core's model measured by physics' sensor models, so their tests (only)
# link sblimp_physics; sblimp_core itself never does.
sblimp_add_gtest(NAME core_estimator_test SOURCES estimator_test.cpp
                 LIBS sblimp::core sblimp::physics sblimp_test_allocation_counter)
# 30 seeds x 60 s of NEES: Release only (label paper), not under ASan.
sblimp_add_gtest(NAME core_estimator_consistency_test SOURCES estimator_test.cpp
                 LIBS sblimp::core sblimp::physics sblimp_test_allocation_counter LABELS paper)
target_compile_definitions(core_estimator_consistency_test PRIVATE SBLIMP_ESTIMATOR_CONSISTENCY)
sblimp_add_gtest(NAME core_flight_computer_test SOURCES flight_computer_test.cpp
                 LIBS sblimp::core sblimp::physics sblimp_test_allocation_counter)
