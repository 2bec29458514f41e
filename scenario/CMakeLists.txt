# scenario/: the config structs, the YAML loader (yaml-cpp stays here), the
# overrides (--set) and the validation. Depends on nothing of the runner.
safecell_module(safecell_scenario
  SOURCES
    scenario_loader.cc
    person_section.cc
    random_walk.cc
    safety_section.cc
    validation_section.cc
    perception_section.cc
    yaml_document.cc
    scenario_base.cc
    formation.cc
    field_bounds.cc
    scenario_overrides.cc
    scenario_validation.cc
  PUBLIC_DEPS safecell_control safecell_twin safecell_validation Eigen3::Eigen
  PRIVATE_DEPS yaml-cpp nlohmann_json::nlohmann_json)
