# Tests of mdqd, mdq-sim, mdq-emit.
mdq_c_test(test_mdqd test_mdqd.c)
target_link_libraries(test_mdqd PRIVATE mdqd_core)
set_target_properties(test_mdqd PROPERTIES C_STANDARD 99 LINKER_LANGUAGE CXX)

# Clock offset on the real ETH Zurich streams: residual with the estimate < without.
add_executable(test_clock_offset_ethz test_clock_offset_ethz.c)
target_link_libraries(test_clock_offset_ethz PRIVATE mdqd_core)
set_target_properties(test_clock_offset_ethz PROPERTIES C_STANDARD 99 LINKER_LANGUAGE CXX)
set(MDQ_ETHZ_DIR ${CMAKE_CURRENT_SOURCE_DIR}/data/ethz_robot_arm_real CACHE PATH "ethz_robot_arm_real data (copied into the repo with its LICENSE)")
add_test(NAME test_clock_offset_ethz COMMAND test_clock_offset_ethz ${MDQ_ETHZ_DIR})

# Replay a simulated log through mdqd (file://), check against truth, read it back with mdq-emit.
add_test(NAME test_mdqd_replay
         COMMAND sh ${CMAKE_SOURCE_DIR}/tests/test_mdqd_replay.sh ${CMAKE_BINARY_DIR}/bin
                 ${CMAKE_SOURCE_DIR}/examples)
# SIGKILL mid-stream, restart on the journal: the same final estimate as a clean run.
add_test(NAME test_mdqd_journal
         COMMAND sh ${CMAKE_SOURCE_DIR}/tests/test_mdqd_journal.sh ${CMAKE_BINARY_DIR}/bin
                 ${CMAKE_SOURCE_DIR}/examples)
# Separate processes over real udpm:// inside a network namespace made by the test.
add_test(NAME test_mdqd_udpm
         COMMAND sh ${CMAKE_SOURCE_DIR}/tests/test_mdqd_udpm.sh ${CMAKE_BINARY_DIR}/bin
                 ${CMAKE_SOURCE_DIR}/examples)
# The demo must keep working.
add_test(NAME demo_mdqd COMMAND sh ${CMAKE_SOURCE_DIR}/scripts/demo.sh ${CMAKE_BINARY_DIR}
         WORKING_DIRECTORY ${CMAKE_SOURCE_DIR})
# Journal sessions: resume line, --new-session archive, missing dir, mdq-emit.
add_test(NAME test_mdqd_session
         COMMAND sh ${CMAKE_SOURCE_DIR}/tests/test_mdqd_session.sh ${CMAKE_BINARY_DIR}/bin
                 ${CMAKE_SOURCE_DIR}/examples)

# mdqd (target_pose_t only, interpolate, --clock-offset auto) vs mdq-calibrate
# --robot/--camera on the real ETH streams: the same pairing engine, the same answer.
add_executable(make_pose_log make_pose_log.c)
target_link_libraries(make_pose_log PRIVATE mdqevlog mdqlcm mdq m)
target_include_directories(make_pose_log PRIVATE ${CMAKE_SOURCE_DIR}/lib)
set_target_properties(make_pose_log PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
add_test(NAME test_mdqd_pair_eth
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_mdqd_pair_eth.sh $<TARGET_FILE:make_pose_log>
                 $<TARGET_FILE:mdqd> $<TARGET_FILE:mdq-calibrate> ${CMAKE_SOURCE_DIR})
add_test(NAME test_mdq_record
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_mdq_record.sh $<TARGET_FILE:make_pose_log>
                 $<TARGET_FILE:mdq-emit> $<TARGET_FILE:mdq-calibrate> ${CMAKE_SOURCE_DIR})

# mdqd at scale: bit-identical file:// replay, sigmas past 2048 samples, a long
# session within its sigmas, mdq_refine_inc's contract.
mdq_c_test(test_mdqd_scale test_mdqd_scale.c)
target_link_libraries(test_mdqd_scale PRIVATE mdqd_core)
set_target_properties(test_mdqd_scale PROPERTIES C_STANDARD 99 LINKER_LANGUAGE CXX)
# mdqd's per-calibration config scale: check|estimate|fixed (judge_scale.h).
mdq_c_test(test_scale_config test_scale_config.c)
target_link_libraries(test_scale_config PRIVATE mdqd_core)
set_target_properties(test_scale_config PROPERTIES C_STANDARD 99 LINKER_LANGUAGE CXX)

# mdq-sim --robot scara|delta --axis-tilt-deg: the log's rotations share one axis, tilted as
# asked; six-axis runs unchanged.
add_executable(test_sim_axis test_sim_axis.c)
target_link_libraries(test_sim_axis PRIVATE mdqlcm mdq m)
set_target_properties(test_sim_axis PROPERTIES C_STANDARD 99 C_STANDARD_REQUIRED ON)
add_test(NAME test_sim_robot
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_sim_robot.sh ${CMAKE_BINARY_DIR}/bin
                 ${CMAKE_SOURCE_DIR}/examples)
# End to end, four-axis: mdq-sim --robot scara -> file:// log -> mdqd with `dof: 4`: published
# status partial without a measurement, ok with the true fix_axis and X within its sigmas.
add_test(NAME test_mdqd_4dof
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_mdqd_4dof.sh ${CMAKE_BINARY_DIR}/bin
                 ${CMAKE_SOURCE_DIR}/examples)
# The same eye-in-hand (mdq-sim --setup eye-in-hand): partial, ok with fix_axis, ok with touch_mm;
# SCARA and delta.
add_test(NAME test_mdqd_4dof_eih
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_mdqd_4dof.sh ${CMAKE_BINARY_DIR}/bin
                 ${CMAKE_SOURCE_DIR}/examples eye-in-hand)
add_test(NAME test_mdqd_4dof_eih_delta
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_mdqd_4dof.sh ${CMAKE_BINARY_DIR}/bin
                 ${CMAKE_SOURCE_DIR}/examples eye-in-hand delta)
# Four-axis, beside calibration_t: calibration_axis_t (the axis, what fixed the height) read
# back by mdq-emit in every format, guidance turning the tool about that axis only; a six-axis
# log publishes none.
add_test(NAME test_mdqd_4dof_axis
         COMMAND sh ${CMAKE_CURRENT_SOURCE_DIR}/test_mdqd_4dof_axis.sh ${CMAKE_BINARY_DIR}/bin
                 ${CMAKE_SOURCE_DIR}/examples)
