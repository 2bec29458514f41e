# control/: the paper's method. Eigen only.
safecell_module(safecell_control
  SOURCES
    catch_up_profile.cc
    cell_controller.cc
    distributed_observer.cc
    formation_envelope.cc
    formation_motion.cc
    graph.cc
    impedance_avoidance.cc
    load_transport_path.cc
    local_control.cc
    message_bus.cc
    plan_geometry.cc
    protective_layer.cc
    reference_estimator.cc
    safety_function.cc
    safety_layer.cc
    separation_rule.cc
    shield.cc
    task_function.cc
    trajectory_scaling.cc
    worker_agent.cc
  PUBLIC_DEPS Eigen3::Eigen)
