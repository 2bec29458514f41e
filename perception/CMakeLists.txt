# perception/: what the leader learns of the operator. For now the ideal
# observer; the camera watchers plug in behind the same interface.
safecell_module(safecell_perception
  SOURCES operator_observer.cc
  PUBLIC_DEPS safecell_control safecell_twin)
