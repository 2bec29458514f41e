# sim/: the cell on one clock, one stage per file (docs/TICK.md).
safecell_module(safecell_sim
  SOURCES
    cell_builder.cc
    catch_up_limits.cc
    formation_geometry.cc
    cell_model.cc
    cell_simulation.cc
    control_stage.cc
    divergence_check.cc
    kinematics_stage.cc
    load_stage.cc
    operator_stage.cc
    perception_scoring.cc
    perception_stage.cc
    plant_stage.cc
    validation_stage.cc
    validation_schedule.cc
    world_stage.cc
  PUBLIC_DEPS safecell_scenario safecell_control safecell_twin safecell_clearance safecell_perception safecell_validation Eigen3::Eigen)
