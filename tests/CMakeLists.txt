find_package(GTest REQUIRED)
include(GoogleTest)

# safecell_test(NAME source.cc LIBS... [COST C] [PCH_GROUP G]): one GoogleTest executable,
# its tests registered with CTest one by one. COST: CTest starts tests of a
# higher cost first (a fresh clone has no timings of its own), so the
# whole-run tests do not end the suite alone on one core. PCH_GROUP: a suite
# with compile definitions of its own (the others share one header).
function(safecell_test name)
  cmake_parse_arguments(T "" "COST;PCH_GROUP" "LIBS" ${ARGN})
  if(NOT T_PCH_GROUP)
    set(T_PCH_GROUP test)
  endif()
  if(NOT T_COST)
    set(T_COST 0)
  endif()
  add_executable(${name} ${T_UNPARSED_ARGUMENTS})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main safecell_warnings)
  safecell_pch(${name} ${T_PCH_GROUP} <gtest/gtest.h>)
  target_compile_definitions(${name} PRIVATE
    SAFECELL_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    SAFECELL_BINARY="$<TARGET_FILE:safecell>")
  # A test counts as skipped only when it says why with "safecell-skip:";
  # GoogleTest's own "[  SKIPPED ]" also marks the tests of a suite whose
  # SetUpTestSuite failed, which must fail, not pass as skipped.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES TIMEOUT 600 SKIP_REGULAR_EXPRESSION "safecell-skip:" COST ${T_COST})
endfunction()

safecell_test(control_test
  control/graph_test.cc
  control/task_function_test.cc
  control/reference_estimator_test.cc
  control/distributed_observer_test.cc
  control/local_control_test.cc
  control/message_bus_test.cc
  control/load_transport_path_test.cc
  control/safety_function_test.cc
  control/trajectory_scaling_test.cc
  control/impedance_avoidance_test.cc
  control/safety_layer_test.cc
  control/protective_layer_test.cc
  control/plan_geometry_test.cc
  control/formation_envelope_test.cc
  control/separation_rule_test.cc
  control/format_test.cc
  control/shield_test.cc
  control/catch_up_profile_test.cc
  control/worker_agent_test.cc
  control/cell_controller_test.cc
  LIBS safecell_control)

safecell_test(twin_test
  twin/cell_world_test.cc
  twin/clearance_conformance_sphere_box_test.cc
  twin/clearance_conformance_capsule_hull_test.cc
  twin/clearance_conformance_resting_test.cc
  twin/clearance_conformance_misuse_test.cc
  twin/clearance_conformance_agreement_test.cc
  twin/clearance_cell_test.cc
  twin/clearance_fallback_test.cc
  twin/euler_zyx_test.cc
  twin/human_avatar_test.cc
  twin/mesh_test.cc
  twin/robot_geometry_test.cc
  twin/robot_model_test.cc
  twin/operator_script_test.cc
  LIBS safecell_clearance
  PCH_GROUP test_twin)
target_compile_definitions(twin_test PRIVATE SAFECELL_GENERATOR="$<TARGET_FILE:generate_meshes>")
add_dependencies(twin_test generate_meshes)

safecell_test(perception_test
  perception/camera_renderer_test.cc
  perception/watchers_test.cc
  perception/image_formation_test.cc
  perception/detector_tracker_test.cc
  perception/sensor_test.cc
  perception/tracker_onset_test.cc
  perception/tracker_consistency_test.cc
  perception/association_test.cc
  perception/worker_pool_test.cc
  perception/motion_blur_test.cc
  perception/view_footprint_test.cc
  perception/bias_consider_test.cc
  LIBS safecell_perception safecell_scenario opencv_imgproc opencv_calib3d)

safecell_test(scenario_test
  scenario/scenario_test.cc
  scenario/scenario_zd_calibration_test.cc
  scenario/scenario_override_test.cc
  scenario/scenario_hostile_input_test.cc
  scenario/scenario_method_fields_test.cc
  scenario/scenario_base_test.cc
  scenario/random_walk_test.cc
  LIBS safecell_scenario)

safecell_test(validation_test
  validation/ssm_test.cc
  validation/verdict_test.cc
  validation/estimate_consistency_test.cc
  validation/error_calibration_test.cc
  validation/run_statistics_test.cc
  LIBS safecell_validation)

safecell_test(sim_test
  sim/formation_geometry_test.cc
  sim/catch_up_limits_test.cc
  sim/validation_stage_test.cc
  sim/two_persons_test.cc
  sim/start_hold_test.cc
  sim/divergence_check_test.cc
  sim/motion_blur_frames_test.cc
  sim/plant_stage_test.cc
  sim/kinematics_stage_test.cc
  sim/motion_bound_test.cc
  sim/load_stage_test.cc
  sim/world_stage_test.cc
  sim/perception_stage_test.cc
  sim/cell_simulation_test.cc
  LIBS safecell_sim)

safecell_test(runner_test
  runner/paper_scenario_test.cc
  runner/validation_run_test.cc
  runner/protective_family_test.cc
  runner/cli_test.cc
  runner/camera_faults_test.cc
  runner/coverage_test.cc
  runner/look_alike_test.cc
  runner/occluder_test.cc
  runner/contact_classes_test.cc
  runner/shield_family_test.cc
  runner/person_estimate_test.cc
  runner/replay_test.cc
  runner/png_file_test.cc
  validation/summary_keys_test.cc
  validation/summary_fixture.cc
  validation/summary_read_back.cc
  LIBS safecell_runner nlohmann_json::nlohmann_json opencv_imgcodecs assimp::assimp)
add_dependencies(runner_test safecell)

# One test per scenario of scenarios/ against tests/golden/NAME.json
# (tools/update_golden.sh rewrites them), and the determinism checks.
safecell_test(golden_test
  golden/golden_test.cc
  golden/determinism_test.cc
  LIBS safecell_runner nlohmann_json::nlohmann_json
  COST 100)

safecell_test(sweep_test
  sweep/sweep_test.cc
  sweep/calibrate_test.cc
  LIBS safecell_sweep safecell_validation nlohmann_json::nlohmann_json opencv_imgcodecs opencv_core
  PCH_GROUP test_mpi)
add_dependencies(sweep_test safecell)

safecell_test(validation_report_test
  validation/report_test.cc
  validation/report_folders_test.cc
  validation/csv_table_test.cc
  validation/run_reader_test.cc
  LIBS safecell_validation_report opencv_imgcodecs opencv_core)
add_dependencies(validation_report_test safecell)

# `import safecell` (apps/python) under pytest, with Debian's interpreter.
if(TARGET _safecell)
  add_test(NAME python.bindings
           COMMAND ${SAFECELL_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/python)
  set_tests_properties(python.bindings PROPERTIES TIMEOUT 600 ENVIRONMENT
    "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SAFECELL_SOURCE_DIR=${PROJECT_SOURCE_DIR};SAFECELL_BINARY=$<TARGET_FILE:safecell>")
endif()

# The installed package: `cmake --install`, the installed program, and a
# consumer built with find_package(safecell) against it (tests/package).
add_test(NAME package.install_consume COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package/install_test.sh ${PROJECT_BINARY_DIR})
set_tests_properties(package.install_consume PROPERTIES TIMEOUT 900)

# The .deb (CPack) installed with apt on a clean Debian 12 root made by
# debootstrap, where it runs and reports the paper scenario (root and
# Debian's archive needed, else skipped saying why; full tier).
add_test(NAME package.deb_clean_root COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package/deb_test.sh ${PROJECT_BINARY_DIR})
set_tests_properties(package.deb_clean_root PROPERTIES TIMEOUT 1200 SKIP_RETURN_CODE 77 COST 100)

# The replay of a 100 s run: the Khronos glTF validator on the .glb, and
# replay.html in headless Chromium at three moments (tests/replay; full tier).
add_test(NAME replay.validator_and_page
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/replay/replay_page_test.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(replay.validator_and_page PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77 COST 100)

# No OpenCV, FCL or Bullet header reachable from the simulation's and the
# clearance's client headers (the compiler's -H list of every file opened).
add_test(NAME house.heavy_headers
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/house/heavy_headers.sh ${CMAKE_CXX_COMPILER} ${PROJECT_SOURCE_DIR}
                 "$<TARGET_PROPERTY:Eigen3::Eigen,INTERFACE_INCLUDE_DIRECTORIES>"
                 "$<TARGET_PROPERTY:opencv_core,INTERFACE_INCLUDE_DIRECTORIES>"
                 "$<TARGET_PROPERTY:Bullet::Collision,INTERFACE_INCLUDE_DIRECTORIES>")
