# safety.enabled: false under the protective method: the layer is off (the
# formation follows its nominal path, always NOMINAL) and drives into the
# person who stands on it: critical contacts, FAIL
# (tests/runner/contact_classes_test.cc).
base: ../../scenarios/stands_on_path.yaml
scenario: stands_on_path_layer_off
duration: 40.0
perception: {mode: ideal}
safety: {enabled: false}
