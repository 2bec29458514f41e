// Scenario validation: one test per class of error, each checking that the
// message names the field; and that every problem is reported at once.
#include "scenario/scenario.h"

#include <cmath>
#include <map>
#include <filesystem>

#include "scenario/field_bounds.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include "tests/test_util.h"

namespace safecell::scenario {
namespace {

using testing::Replace;

std::string Paper() { return testing::ReadFile(testing::SourcePath("scenarios/paper.yaml")); }
// paper.yaml with Z_d declared: its calibration (of these very watchers and
// this cell) would not fit a test's other cell or sensor.
std::string PaperDeclaredZd() {
  return Replace(Paper(), "  z_d: {calibration: calibration/paper_cell.json}\n", "");
}

// The problems reported for `yaml`, or none.
std::vector<std::string> Problems(const std::string& yaml) {
  try {
    LoadScenarioFromString(yaml, "test.yaml", testing::SourcePath("scenarios"));
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("test.yaml"), std::string::npos);
    return e.problems();
  }
  return {};
}

// Exactly one problem, starting with the field path `field`, mentioning `what`.
void ExpectOneProblem(const std::string& yaml, const std::string& field, const std::string& what) {
  const auto p = Problems(yaml);
  ASSERT_EQ(p.size(), 1u) << (p.empty() ? "no problem reported" : p[0]);
  EXPECT_EQ(p[0].rfind(field + ":", 0), 0u) << p[0];
  EXPECT_NE(p[0].find(what), std::string::npos) << p[0];
}

TEST(Scenario, ThePaperScenarioIsValid) {
  const ScenarioConfig c = LoadScenario(testing::SourcePath("scenarios/paper.yaml"));
  EXPECT_EQ(c.workers.size(), 3u);
  EXPECT_EQ(c.leader, 0);
  EXPECT_EQ(c.controller.gains.estimator.k1, 200.0);
  EXPECT_EQ(c.controller.gains.observer.k_o, 20.0);
  EXPECT_EQ(c.controller.safety.f_min, 3.5);
  EXPECT_EQ(c.controller.safety.f.g2, 0.5);
  EXPECT_EQ(c.controller.safety.impedance.D(1, 1), 6.5);
  EXPECT_EQ(c.waypoints.size(), 13u);
  EXPECT_EQ(c.loads.size(), 2u);
  EXPECT_EQ(c.waypoints[0].grasp, "load1");
  EXPECT_DOUBLE_EQ(c.persons[0].stature, 1.75);
  EXPECT_TRUE(c.world_enabled);
  EXPECT_EQ(c.watchers.size(), 2u);
  EXPECT_TRUE(std::filesystem::exists(c.urdf_path));
}

TEST(Scenario, EveryScenarioInTheLibraryIsValid) {
  int n = 0;
  for (const auto& e : std::filesystem::directory_iterator(testing::SourcePath("scenarios"))) {
    if (e.path().extension() != ".yaml") continue;
    EXPECT_NO_THROW(LoadScenario(e.path().string())) << e.path();
    ++n;
  }
  EXPECT_GE(n, 3);
}

TEST(Scenario, TheValidationSection) {
  const ScenarioConfig d = LoadScenario(testing::SourcePath("scenarios/paper.yaml"));
  EXPECT_TRUE(d.validation.enabled);
  EXPECT_EQ(d.validation.backend, "fcl");
  EXPECT_DOUBLE_EQ(d.validation.ssm.human_speed, 1.6);  // ISO 13855
  const ScenarioConfig c = LoadScenarioFromString(
      Paper() + "\nvalidation:\n  backend: bullet\n  min_human_clearance: 0.2\n  ssm: {reaction_time: 0.3, intrusion: 0.208}\n",
      "test.yaml", testing::SourcePath("scenarios"));
  EXPECT_EQ(c.validation.backend, "bullet");
  EXPECT_DOUBLE_EQ(c.validation.min_human_clearance, 0.2);
  EXPECT_DOUBLE_EQ(c.validation.ssm.reaction_time, 0.3);
  EXPECT_DOUBLE_EQ(c.validation.ssm.intrusion, 0.208);
  ExpectOneProblem(Paper() + "\nvalidation: {backend: ode}\n", "validation.backend", "fcl");
  ExpectOneProblem(Paper() + "\nvalidation: {ssm: {robot_deceleration: 0}}\n", "validation.ssm.robot_deceleration", "> 0");
}

TEST(Scenario, UnknownKey) {
  ExpectOneProblem(Replace(Paper(), "  k_o: 20.0", "  k_o: 20.0\n  k_0: 20.0"), "control.k_0", "unknown key");
}

TEST(Scenario, MissingField) {
  ExpectOneProblem(Replace(Paper(), "  k_o: 20.0\n", ""), "control.k_o", "missing");
}

TEST(Scenario, WrongType) {
  ExpectOneProblem(Replace(Paper(), "k_o: 20.0", "k_o: fast"), "control.k_o", "must be a number, got 'fast'");
  ExpectOneProblem(Replace(Paper(), "k_o: 20.0", "k_o: [1, 2]"), "control.k_o", "must be a number");
  ExpectOneProblem(Replace(Paper(), "k_o: 20.0", "k_o: .nan"), "control.k_o", "finite");
  ExpectOneProblem(Replace(Paper(), "base_start: [-3.0, 3.25]", "base_start: [-3.0]"),
                   "robots.workers[0].base_start", "list of 2 numbers");
}

TEST(Scenario, DisconnectedGraph) {
  ExpectOneProblem(Replace(Paper(), "edges: [[wo1, wo2], [wo2, wo3], [wo3, wo1]]", "edges: [[wo1, wo2]]"),
                   "graph.edges", "not connected");
}

TEST(Scenario, LeaderThatIsNotAWorker) {
  const auto p = Problems(Replace(Paper(), "leader: wo1", "leader: wa1"));
  ASSERT_GE(p.size(), 1u);
  EXPECT_EQ(p[0].rfind("graph.leader:", 0), 0u) << p[0];
  EXPECT_NE(p[0].find("'wa1' is not a worker"), std::string::npos) << p[0];
}

TEST(Scenario, NonPositiveGain) {
  ExpectOneProblem(Replace(Paper(), "k_sigma: 10.0", "k_sigma: -1"), "control.k_sigma", "got -1 (a gain (> 0))");
  ExpectOneProblem(Replace(Paper(), "k_r2: 12.0", "k_r2: 0"), "safety.impedance.k_r2", "must be > 0");
  ExpectOneProblem(Replace(Paper(), "K: [10.0, 10.0, 10.0]", "K: [10.0, 0.0, 10.0]"), "safety.impedance.K",
                   "positive definite");
}

TEST(Scenario, NegativeFMin) {
  ExpectOneProblem(Replace(Paper(), "f_min: 3.5", "f_min: -0.5"), "safety.f_min", "got -0.5 (the paper requires f_min >= 0)");
}

TEST(Scenario, FileThatDoesNotExist) {
  try {
    LoadScenario("/no/such/scenario.yaml");
    FAIL();
  } catch (const ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("/no/such/scenario.yaml"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("does not exist"), std::string::npos) << e.what();
  }
}

TEST(Scenario, MissingUrdfNamesTheResolvedPath) {
  ExpectOneProblem(Replace(Paper(), "../assets/worker/smart5six_worker.urdf", "../assets/nope.urdf"), "robots.urdf",
                   "assets/nope.urdf' does not exist");
}

TEST(Scenario, NotYaml) {
  const auto p = Problems("scenario: [unclosed\n");
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("line"), std::string::npos) << p[0];
}

TEST(Scenario, TheCellsSections) {
  ExpectOneProblem(Replace(Paper(), "grasp: load1}", "grasp: load9}"), "task.waypoints[0].grasp", "not one of task.loads");
  ExpectOneProblem(Replace(Paper(), "stature: 1.75", "stature: 3.0"), "operator.stature", "[1, 2.2] m");
  ExpectOneProblem(Replace(Paper(), "margin: 0.001", "margin: 0.04"), "world.margin", "[0, 0.01] m");
  ExpectOneProblem(Replace(Paper(), "meshes: ../assets/meshes", "meshes: ../assets/nothing"), "cell.meshes", "does not exist");
  ExpectOneProblem(Replace(Paper(), "kind: depositing", "kind: conveyor"), "cell.stations[2].kind", "must be one of");
}

// cell.occluders: boxes on the floor, each named, sized and (optionally) turned.
TEST(Scenario, Occluders) {
  const std::string stations = "    - {name: w2, kind: waypoint, position: [-1.559, -2.630]}\n";
  auto with = [&](const std::string& occluders) {
    return Replace(PaperDeclaredZd(), stations, stations + "  occluders:\n" + occluders);
  };
  const ScenarioConfig c = LoadScenarioFromString(
      with("    - {name: pillar, position: [1.0, 2.0], size: [0.4, 0.5, 3.0], yaw_deg: 90}\n"), "occluders.yaml",
      testing::SourcePath("scenarios"));
  ASSERT_EQ(c.occluders.size(), 1u);
  EXPECT_EQ(c.occluders[0].name, "pillar");
  EXPECT_EQ(c.occluders[0].position, Eigen::Vector2d(1.0, 2.0));
  EXPECT_EQ(c.occluders[0].size, Eigen::Vector3d(0.4, 0.5, 3.0));
  EXPECT_DOUBLE_EQ(c.occluders[0].yaw, M_PI / 2);
  ExpectOneProblem(with("    - {name: pillar, position: [1.0, 2.0]}\n"), "cell.occluders[0].size", "missing");
  ExpectOneProblem(with("    - {name: pillar, position: [1.0, 2.0], size: [0.4, 0.0, 3.0]}\n"),
                   "cell.occluders[0].size[1]", "[0.01, 50] m");
  ExpectOneProblem(with("    - {name: ds, position: [1.0, 2.0], size: [0.4, 0.4, 3.0]}\n"), "cell.occluders[0].name",
                   "already names a station or an occluder");
  ExpectOneProblem(with("    - {name: pillar, position: [1.0, 2.0], size: [0.4, 0.4, 3.0], colour: red}\n"),
                   "cell.occluders[0].colour", "unknown key");
}

TEST(Scenario, EveryProblemIsReportedAtOnce) {
  std::string y = Paper();
  y = Replace(y, "k_sigma: 10.0", "k_sigma: -1");
  y = Replace(y, "f_min: 3.5", "f_min: -0.5");
  y = Replace(y, "  k_o: 20.0", "  k_o: 20.0\n  gain_typo: 1");
  y = Replace(y, "{walk_to: bs2, speed: 1.2}", "{walk_to: bs9, speed: 1.2}");
  const auto p = Problems(y);
  ASSERT_EQ(p.size(), 4u);
  std::string all;
  for (const auto& s : p) all += s + "\n";
  for (const char* field : {"control.k_sigma:", "safety.f_min:", "control.gain_typo:", "operator.script[5].walk_to:"}) {
    EXPECT_NE(all.find(field), std::string::npos) << field << " not in\n" << all;
  }
}


// ---- perception.z_d.calibration: a calibration file, checked ----

TEST(ZdCalibration, AFileThatIsMissingMalformedOrOfAnotherCellIsAProblemNamingTheField) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("safecell_zd_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string fingerprint =
      LoadScenarioFromString(Paper(), "test.yaml", testing::SourcePath("scenarios"), {{"perception.z_d", "~"}})
          .perception_fingerprint;
  auto load = [&](const std::string& file) {
    return LoadScenarioFromString(Paper(), "test.yaml", testing::SourcePath("scenarios"),
                                  {{"perception.z_d", "~"}, {"perception.z_d.calibration", file}});
  };
  auto problem = [&](const std::string& file) -> std::string {
    try {
      load(file);
    } catch (const ScenarioError& e) {
      EXPECT_EQ(e.problems().size(), 1u);
      return e.problems().empty() ? "" : e.problems()[0];
    }
    return "";
  };
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream((dir / name).string()) << text;
    return (dir / name).string();
  };
  const std::string good = "{\"format\": \"safecell.calibration\", \"version\": 1, \"k\": 3.4, \"walks\": 100, "
                           "\"tracked_ticks\": 16000000, \"target_exceedance\": 1e-4, \"z_d_floor_m\": 0.1, \"cell_fingerprint\": \"" +
                           fingerprint + "\"}";
  const ScenarioConfig c = load(write("good.json", good));
  EXPECT_DOUBLE_EQ(c.validation.ssm.uncertainty_sigmas, 3.4);
  EXPECT_EQ(c.validation.ssm.z_d_source, "good.json: 100 walks, 16000000 tracked ticks, at most 1e-04 of them over");
  std::string p = problem((dir / "absent.json").string());
  EXPECT_EQ(p.rfind("perception.z_d.calibration: cannot read", 0), 0u) << p;
  EXPECT_NE(p.find("safecell calibrate"), std::string::npos) << p;
  p = problem(write("broken.json", "{\"format\": "));
  EXPECT_NE(p.find("is not JSON"), std::string::npos) << p;
  p = problem(write("other.json", "{\"format\": \"safecell.summary\"}"));
  EXPECT_NE(p.find("format"), std::string::npos) << p;
  p = problem(write("nan.json", testing::Replace(good, "\"k\": 3.4", "\"k\": -1")));
  EXPECT_NE(p.find(": k must be a number in (0, 20]"), std::string::npos) << p;
  p = problem(write("elsewhere.json", testing::Replace(good, fingerprint, "0123")));
  EXPECT_NE(p.find("cell_fingerprint differs"), std::string::npos) << p;
  p = problem(write("floor.json", testing::Replace(good, "\"z_d_floor_m\": 0.1", "\"z_d_floor_m\": 0.2")));
  EXPECT_NE(p.find("floor at 0.2"), std::string::npos) << p;
  fs::remove_all(dir);
}

// The fingerprint a Z_d calibration is checked against moves with every
// bounded field of the cameras, the perception settings and the cell's
// layout (a field left out of it would let a calibration of other cameras
// pass), and not with a written-out default, the mode or z_d.
TEST(ZdCalibration, TheFingerprintMovesWithEveryFieldOfTheWatchersThePerceptionAndTheCell) {
  // The paper cell with an occluder and a camera fault, so that every list has an item.
  std::string text = Replace(Paper(), "  stations:\n",
                             "  occluders:\n    - {name: pillar, position: [5.0, 4.0], size: [0.4, 0.4, 3.0]}\n"
                             "  stations:\n");
  text = Replace(text, "psf_sigma_px: 0.6}", "psf_sigma_px: 0.6, faults: [{kind: dark, from: 50, to: 51}]}");
  auto fingerprint = [&](const std::vector<FieldOverride>& o) {
    return LoadScenarioFromString(text, "test.yaml", testing::SourcePath("scenarios"), o).perception_fingerprint;
  };
  const std::string base = fingerprint({{"perception.z_d", "~"}});
  EXPECT_EQ(fingerprint({{"perception.z_d", "~"}, {"perception.mode", "ideal"}}), base);
  EXPECT_EQ(fingerprint({{"perception.z_d", "~"}, {"watchers[0].pixel_samples", "1"}}), base) << "a default, written";
  int moved = 0;
  for (const FieldBound& b : FieldBounds()) {
    std::string path = b.path;
    if (path.rfind("watchers[].", 0) != 0 && path.rfind("perception.", 0) != 0 && path.rfind("cell.", 0) != 0) continue;
    for (size_t at; (at = path.find("[]")) != std::string::npos;) path.replace(at, 2, "[0]");
    // A value inside the bounds that no default or shipped value takes.
    double v = b.lo + 0.37 * (std::min(b.hi, b.lo + 10.0) - b.lo);
    if (b.integer) v = std::ceil(v);
    if (path == "perception.sensor.exposure_max_ms") v = 40.0;  // above exposure_min_ms
    if (path == "watchers[0].faults[0].to") v = 52.0;           // after its from
    std::ostringstream value;
    value.precision(17);
    value << v;
    std::string moved_to;
    try {
      moved_to = fingerprint({{"perception.z_d", "~"}, {path, value.str()}});
    } catch (const ScenarioError& e) {
      ADD_FAILURE() << path << " = " << value.str() << " does not load: " << e.what();
      continue;
    }
    EXPECT_NE(moved_to, base) << path << " = " << value.str() << " leaves the fingerprint as it was";
    ++moved;
  }
  EXPECT_GE(moved, 30);
}

// ---- Overrides (--set PATH=VALUE): the same checks as the file ----

ScenarioConfig WithSet(const std::vector<std::string>& sets) {
  std::vector<FieldOverride> o;
  for (const auto& s : sets) o.push_back(ParseOverride(s));
  return LoadScenarioFromString(Paper(), "test.yaml", testing::SourcePath("scenarios"), o);
}

std::vector<std::string> SetProblems(const std::vector<std::string>& sets) {
  try {
    WithSet(sets);
  } catch (const ScenarioError& e) {
    return e.problems();
  }
  return {};
}

TEST(ScenarioOverride, SetsAFieldInAListAndInAMapping) {
  const ScenarioConfig c = WithSet({"operator.script[3].speed=1.4", "network.drop_probability=0.1", "seed=9"});
  EXPECT_DOUBLE_EQ(c.persons[0].script.actions[3].speed, 1.4);
  EXPECT_DOUBLE_EQ(c.controller.bus.drop_probability, 0.1);
  EXPECT_EQ(c.seed, 9u);
}

TEST(ScenarioOverride, TheValueIsYaml) {
  const ScenarioConfig c = WithSet({"cell.floor_size=[15, 11]", "perception.z_d=~"});
  EXPECT_DOUBLE_EQ(c.floor_size.x(), 15.0);
  EXPECT_DOUBLE_EQ(c.floor_size.y(), 11.0);
}

TEST(ScenarioOverride, AMisspelledKeyListsTheValidKeysAtThatLevel) {
  const auto p = SetProblems({"network.drop_probabilty=0.1"});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].rfind("network.drop_probabilty:", 0), 0u) << p[0];
  EXPECT_NE(p[0].find("drop_probability"), std::string::npos) << p[0];
  EXPECT_NE(p[0].find("delay_ticks"), std::string::npos) << p[0];
}

TEST(ScenarioOverride, AWrongTypeIsTheFilesError) {
  const auto p = SetProblems({"control.k_o=fast"});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].rfind("control.k_o:", 0), 0u) << p[0];
}

TEST(ScenarioOverride, AnIndexOutOfRangeOrIntoAMappingIsRefused) {
  auto p = SetProblems({"operator.script[99].speed=1"});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("--set operator.script[99].speed"), std::string::npos) << p[0];
  EXPECT_NE(p[0].find("out of range"), std::string::npos) << p[0];
  p = SetProblems({"network[0]=1"});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("not a list"), std::string::npos) << p[0];
  p = SetProblems({"duration.x=1"});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("not a mapping"), std::string::npos) << p[0];
}

TEST(ScenarioOverride, AMalformedOverrideIsRefused) {
  EXPECT_THROW(ParseOverride("duration"), ScenarioError);
  EXPECT_THROW(ParseOverride("=3"), ScenarioError);
  const auto p = SetProblems({"operator..speed=1"});
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("empty key"), std::string::npos) << p[0];
}

TEST(Scenario, AKeyThatIsAListOrAMappingIsAProblemNotACrash) {
  auto p = Problems(Replace(Paper(), "network:\n", "network:\n  ? [a, b]\n  : 1\n"));
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("a key must be a plain name"), std::string::npos) << p[0];
  p = Problems(Replace(Paper(), "network:\n", "network:\n  {x: 1}: 2\n"));
  ASSERT_EQ(p.size(), 1u);
  EXPECT_NE(p[0].find("a key must be a plain name"), std::string::npos) << p[0];
}

}  // namespace

// Several persons: `operators:` a list of named persons (vests orange then
// yellow by default); the two forms are exclusive; names are unique; two
// may share a vest (the watchers then associate, not match colours).
TEST(Scenario, SeveralOperatorsAreAListOfNamedPersons) {
  const std::string two = testing::ReadFile(testing::SourcePath("scenarios/two_operators.yaml"));
  const ScenarioConfig c = LoadScenarioFromString(two, "two_operators.yaml", testing::SourcePath("scenarios"));
  ASSERT_EQ(c.persons.size(), 2u);
  EXPECT_EQ(c.persons[0].name, "ana");
  EXPECT_EQ(c.persons[1].name, "ben");
  EXPECT_EQ(c.persons[1].vest, twin::Vest::kYellow);
  EXPECT_DOUBLE_EQ(c.persons[1].stature, 1.85);
  EXPECT_EQ(c.persons[1].script.actions.size(), 4u);
  const ScenarioConfig p = LoadScenarioFromString(Paper(), "paper.yaml", testing::SourcePath("scenarios"));
  ASSERT_EQ(p.persons.size(), 1u);
  EXPECT_EQ(p.persons[0].name, "operator");
  EXPECT_EQ(p.persons[0].vest, twin::Vest::kOrange);

  EXPECT_TRUE(Problems(Replace(two, "    vest: yellow", "    vest: orange")).empty());
  ExpectOneProblem(Replace(two, "    vest: yellow", "    vest: green"), "operators[1].vest", "'orange' or 'yellow'");
  ExpectOneProblem(Replace(two, "  - name: ben", "  - name: ana"), "operators[1].name", "already");
  ExpectOneProblem(Replace(two, "  - name: ben\n", "  - \n"), "operators[1].name", "missing");
  ExpectOneProblem(two + "\noperator: {start: bs1, stature: 1.75, script: [{pause: 1}]}\n", "operators", "not both");
}

}  // namespace safecell::scenario

namespace safecell::scenario {
namespace {

// Silent acceptance, each refused with the field named (issue: hostile input).
TEST(HostileInput, DuplicateKeysAreAnErrorNotTheFirstValueWinning) {
  ExpectOneProblem(Paper() + "\nseed: 3\n", "seed", "given twice");
  ExpectOneProblem(testing::Replace(Paper(), "  k_o: 20.0", "  k_o: 20.0\n  k_o: 5.0"), "control.k_o", "given twice");
}

// After "---", after a document end "..." (CRLF lines too), and after a
// directive; a "---" inside a block scalar is text, not a document.
TEST(HostileInput, ASecondYamlDocumentIsAnError) {
  for (const std::string& tail : {std::string("\n---\nscenario: other\n"), std::string("\n...\nscenario: other\n"),
                                  std::string("\r\n...\r\n--- {scenario: other}\r\n"),
                                  std::string("\n...\n%YAML 1.2\n---\nscenario: other\n")}) {
    const auto p = Problems(Paper() + tail);
    ASSERT_EQ(p.size(), 1u) << tail;
    EXPECT_NE(p[0].find("second YAML document"), std::string::npos) << p[0];
  }
  const auto text = Problems(testing::Replace(Paper(), "scenario: paper", "scenario: paper\nnotes: |\n  ---\n  text"));
  ASSERT_EQ(text.size(), 1u);
  EXPECT_EQ(text[0].rfind("notes: unknown key", 0), 0u) << text[0];  // one document, with an unknown key
}

TEST(HostileInput, IntegerFieldsRejectOutOfRangeAndNonIntegersInsteadOfTruncating) {
  ExpectOneProblem(testing::Replace(Paper(), "delay_ticks: 1 ", "delay_ticks: 4294967297 "), "network.delay_ticks",
                   "[0, 1000]");
  ExpectOneProblem(testing::Replace(Paper(), "resolution: [640, 480]", "resolution: [640.9, 480]"),
                   "watchers[0].resolution[0]", "integer");
  ExpectOneProblem(testing::Replace(Paper(), "resolution: [640, 480]", "resolution: [640, 16.5]"),
                   "watchers[0].resolution[1]", "integer");
}

// Absurd but finite values: each refused, naming the range and why.
TEST(HostileInput, AbsurdFiniteValuesAreRefusedWithTheirRange) {
  ExpectOneProblem(testing::Replace(Paper(), "duration: 100.0", "duration: 1e300"), "duration", "[0, 86400]");
  ExpectOneProblem(testing::Replace(Paper(), "log_period: 0.01", "log_period: 1e300"), "log_period", "[0.0001, 60]");
  ExpectOneProblem(testing::Replace(Paper(), "  k1: 200.0", "  k1: 1e300"), "control.k1", "[0, 1e+06]");
  ExpectOneProblem(testing::Replace(Paper(), "floor_size: [16.0, 12.0]", "floor_size: [0.0, 12.0]"),
                   "cell.floor_size[0]", "[2, 200]");
  ExpectOneProblem(testing::Replace(Paper(), "{at: ps1, height: 1.10, move: 2.0}", "{at: ps1, height: -5, move: 2.0}"),
                   "task.waypoints[1].height", "[0, 3]");
  ExpectOneProblem(testing::Replace(Paper(), "fps: 30", "fps: 1e-9"), "watchers[0].fps", "[0.1, 1000]");
  ExpectOneProblem(testing::Replace(Paper(), "- {pause: 6.0}", "- {pause: 1e8}"), "operator.script[0].pause",
                   "[0, 86400]");
  ExpectOneProblem(testing::Replace(Paper(), "initial_estimate_error: {position: 0.05",
                                    "initial_estimate_error: {position: 1e300"),
                   "control.initial_estimate_error.position", "[0, 1]");
}

TEST(HostileInput, ResourceGuardsRefuseBeforeAnythingRuns) {
  // 10 h at 0.1 ms: 3.6e8 ticks.
  ExpectOneProblem(testing::Replace(testing::Replace(Paper(), "duration: 100.0", "duration: 36000"),
                                    "time_step: 0.001", "time_step: 0.0001"),
                   "duration", "1e8 ticks");
  // Robots stacked on one spot.
  ExpectOneProblem(testing::Replace(Paper(), "base_start: [-4.2557, 1.075]", "base_start: [-3.0, 3.0]"),
                   "robots.workers[1].base_start", "1.15 m");
}

// Every numeric field the scenarios read has a bound in the table, and the
// table's every entry is read by some scenario (scenarios/*.yaml, plus the
// optional sections written out below): no number goes unchecked, no
// bound is stale.
TEST(HostileInput, EveryNumericFieldHasABoundAndEveryBoundIsUsed) {
  namespace fs = std::filesystem;
  for (const auto& e : fs::directory_iterator(testing::SourcePath("scenarios"))) {
    if (e.path().extension() == ".yaml") LoadScenario(e.path().string());
  }
  // The optional fields no shipped scenario sets.
  std::string all = testing::Replace(PaperDeclaredZd(), "  lost_after: 0.5 ", "  link: {jitter: 0.02, drop_probability: 0.05}\n  lost_after: 0.5 ");
  all = testing::Replace(all, "psf_sigma_px: 0.6}", "psf_sigma_px: 0.6, pixel_samples: 2, drop_probability: 0.01,\n     faults: [{kind: dark, from: 10, to: 12}]}");
  all += "\nvalidation:\n  min_human_clearance: 0.1\n  ssm: {human_speed: 1.6, human_speed_near: 2.0, limb_speed: 2.0, "
         "reaction_time: 0.1, robot_deceleration: 1.0,"
         " intrusion: 0.1, position_uncertainty: 0.1, uncertainty_sigmas: 3, robot_uncertainty: 0.001}\n";
  // The protective layer's section, read only under method: protective.
  const std::string protective = testing::Replace(
      testing::ReadFile(testing::SourcePath("scenarios/head_on.yaml")), "\nsafety:\n",
      "\nsafety:\n  method: protective\n  protective: {v_human: 1.6, t_reaction: 0.25, "
      "brake_accel: 2, intrusion: 0.1, body_radius: 0.35, sigma_k: 3, z_d_min: 0.05, switch_margin: 0.2, "
      "release_margin: 0.3, release_hold: 1, release_horizon: 3, evade_speed: 0.5, evade_accel: 1, "
      "evade_gain: 2, response_time: 0.25, return_speed: 0.3, return_gain: 2, return_tol: 0.002, "
      "obstacle_clearance: 0.05, obstacle_rate: 2, envelope_margin: 0.1, base_drift_margin: 0.35}\n");
  ASSERT_NE(protective.find("base_drift_margin: 0.35"), std::string::npos);
  LoadScenarioFromString(protective, "protective.yaml", testing::SourcePath("scenarios"));
  // The shield's section, read only under method: shield (random_walk's).
  const std::string shield = testing::Replace(
      testing::ReadFile(testing::SourcePath("scenarios/random_walk.yaml")), "\nsafety:\n  method: shield\n",
      "\nsafety:\n  method: shield\n  shield: {human_speed: 1.6, human_speed_near: 2.0, limb_speed: 1.6, "
      "reach_radius: 0.825, sigma_k: 3, z_d_min: 0.1, t_reaction: 0.1, intrusion: 0.1, stop_decel: 2, "
      "stop_time_min: 0.1, brake_accel: 1, interval: 0.05, reserve_margin: 0.05, crawl_rate: 0.05, "
      "resume_margin: 0.1, resume_hold: 0.5, envelope_margin: 0.1, base_drift_margin: 0.35}\n");
  ASSERT_NE(shield.find("crawl_rate: 0.05"), std::string::npos);
  LoadScenarioFromString(shield, "shield.yaml", testing::SourcePath("scenarios"));
  all = testing::Replace(all, "    - {name: load1, at: ps1, height: 0.85}",
                         "    - {name: load1, at: [-3.0, 1.8], height: 0.85, yaw_deg: 0}");
  all = testing::Replace(all, "{at: ps1, height: 0.85, dwell: 2.0, grasp: load1}",
                         "{at: [-3.0, 1.8], height: 0.85, yaw_deg: 0, dwell: 2.0, grasp: load1}");
  all = testing::Replace(all, "    - {name: w2, kind: waypoint, position: [-1.559, -2.630]}\n",
                         "    - {name: w2, kind: waypoint, position: [-1.559, -2.630]}\n  occluders:\n"
                         "    - {name: pillar, position: [1.75, 3.0], size: [0.4, 0.4, 3.0], yaw_deg: 10}\n");
  LoadScenarioFromString(all, "all_fields.yaml", testing::SourcePath("scenarios"));
  const auto unbounded = UnboundedFieldsSeen();
  for (const auto& p : unbounded) ADD_FAILURE() << p << " is read as a number but has no bound in scenario/field_bounds.cc";
  const auto used = BoundedFieldsSeen();
  for (const FieldBound& b : FieldBounds()) {
    EXPECT_TRUE(used.count(b.path)) << b.path << " has a bound but no scenario here reads it";
  }
}

// docs/SCENARIO_FIELDS.md is the table, as `safecell fields` prints it.
TEST(HostileInput, TheFieldsPageIsTheTable) {
  const std::string page = testing::ReadFile(testing::SourcePath("docs/SCENARIO_FIELDS.md"));
  EXPECT_EQ(page, FieldBoundsMarkdown()) << "regenerate: build/safecell fields > docs/SCENARIO_FIELDS.md";
}

}  // namespace
}  // namespace safecell::scenario

namespace safecell::scenario {
namespace {

// Found by tests/fuzz/fuzz_scenario (a timeout: 1.4 GB and counting): on
// ", x" yaml-cpp 0.7's LoadAll yields documents without end. The loader
// parses at most two documents, and answers at once.
TEST(HostileInput, TheParserCannotLoopOnAnInvalidStream) {
  for (const char* text : {", thede", "# a comment\n, thede", ",", ", a\n---\n, b"}) {
    const auto p = Problems(text);
    ASSERT_FALSE(p.empty()) << text;
    EXPECT_NE(p[0].find("(top level)"), std::string::npos) << p[0];
  }
}

}  // namespace
}  // namespace safecell::scenario

namespace safecell::scenario {
namespace {

// Found by tests/fuzz/fuzz_scenario (a timeout): the duplicate-key walk
// followed every alias, 4^levels nodes for an alias bomb, and looped on an
// alias of its own anchor. Each node is now visited once.
TEST(HostileInput, AnAliasBombOrASelfAliasIsWalkedOnce) {
  std::string bomb = Paper() + "\nbomb0: &b0 [x, x, x, x]\n";
  for (int i = 1; i <= 14; ++i) {  // 4^14 = 2.7e8 nodes if expanded
    bomb += "bomb" + std::to_string(i) + ": &b" + std::to_string(i) + " [*b" + std::to_string(i - 1) + ", *b" +
            std::to_string(i - 1) + ", *b" + std::to_string(i - 1) + ", *b" + std::to_string(i - 1) + "]\n";
  }
  const auto p = Problems(bomb);
  ASSERT_FALSE(p.empty());
  EXPECT_NE(p[0].find("unknown key"), std::string::npos) << p[0];
  const auto q = Problems(testing::ReadFile(testing::SourcePath("tests/fuzz/corpus/scenario/regression_alias_walk.yaml")));
  EXPECT_FALSE(q.empty());
}

TEST(HostileInput, AFieldsPatternReplacesEveryListIndexAndNothingElse) {
  EXPECT_EQ(FieldPattern("robots.workers[12].base[0]"), "robots.workers[].base[]");
  EXPECT_EQ(FieldPattern("operators[3].script[0].speed"), "operator.script[].speed");
  EXPECT_EQ(FieldPattern("a[x].b[].c[1"), "a[x].b[].c[1");
  EXPECT_EQ(FieldPattern("plain.key"), "plain.key");
}

}  // namespace
}  // namespace safecell::scenario

namespace safecell::scenario {
namespace {

// The watchers' faults and sensor: bad values named by their path, and the
// replaced `noise:` section says what replaced it.
TEST(HostileInput, CameraFaultsAndTheSensorAreChecked) {
  const std::string paper = PaperDeclaredZd();
  auto with_fault = [&](const std::string& fault) {
    return testing::Replace(paper, "psf_sigma_px: 0.6}", "psf_sigma_px: 0.6, faults: [" + fault + "]}");
  };
  ExpectOneProblem(with_fault("{kind: blink, from: 1, to: 2}"), "watchers[0].faults[0].kind", "'dark'");
  ExpectOneProblem(with_fault("{kind: dark, from: 3, to: 2}"), "watchers[0].faults[0].to", "later than from");
  ExpectOneProblem(testing::Replace(paper, "psf_sigma_px: 0.6}", "psf_sigma_px: 0.6, drop_probability: 1.5}"),
                   "watchers[0].drop_probability", "[0, 1]");
  ExpectOneProblem(testing::Replace(paper, "  lost_after: 0.5 ", "  noise: {read: 2.0}\n  lost_after: 0.5 "),
                   "perception.noise", "perception.sensor");
  ExpectOneProblem(testing::Replace(paper, "quantum_efficiency: 0.65", "quantum_efficiency: 1.3"),
                   "perception.sensor.quantum_efficiency", "[0, 1]");
  ExpectOneProblem(testing::Replace(paper, "bit_depth: 12", "bit_depth: 4"), "perception.sensor.bit_depth", "[8, 16]");
  // The shortest exposure must fit in every watcher's frame period (30 fps: 33.3 ms).
  const auto slow = Problems(testing::Replace(testing::Replace(paper, "exposure_min_ms: 0.02", "exposure_min_ms: 40"),
                                              "exposure_max_ms: 30.0", "exposure_max_ms: 50"));
  ASSERT_EQ(slow.size(), 2u);  // one per watcher, each named
  EXPECT_NE(slow[0].find("perception.sensor.exposure_min_ms: 40 ms is longer than watchers[0] (wa1)"), std::string::npos);
  EXPECT_NE(slow[1].find("watchers[1] (wa2)"), std::string::npos);
}

}  // namespace
}  // namespace safecell::scenario

namespace safecell::scenario {
namespace {

// Every field that only one safety method reads (the table of field bounds:
// safety.shield.* for the shield, safety.protective.* for the protective
// layer, safety.impedance.* for the paper's law) is honoured under its own
// method and refused, with the reason and the way out, under each other.
// Fields the table does not bound (the impedance matrices) are walked by
// hand.
struct MethodScenario {
  std::string section;                     // "safety.shield."
  std::string file;                        // a scenario of that method ...
  std::vector<FieldOverride> method;       // ... with these overrides
};

std::vector<MethodScenario> MethodScenarios() {
  const std::string head_on = testing::SourcePath("scenarios/head_on.yaml");  // the default method, the shield
  return {{"safety.shield.", head_on, {}},
          {"safety.protective.", head_on, {{"safety.method", "protective"}}},
          {"safety.impedance.", testing::SourcePath("scenarios/paper.yaml"), {}}};  // method: paper
}

TEST(MethodFields, EachMethodSpecificFieldIsHonouredUnderItsMethodAndRefusedUnderTheOthers) {
  std::vector<std::pair<std::string, std::string>> fields;  // path, a valid value
  for (const FieldBound& b : FieldBounds()) {
    const std::string path = b.path;
    bool specific = false;
    for (const auto& m : MethodScenarios()) specific = specific || path.rfind(m.section, 0) == 0;
    if (!specific || path.find("[]") != std::string::npos) continue;
    // A value inside the bounds that no check beyond them refuses: the midpoint, or just above lo.
    double v = std::isfinite(b.hi) ? 0.5 * (b.lo + b.hi) : b.lo + 1.0;
    if (path == "safety.protective.v_human") v = 2.0;
    if (path == "safety.protective.brake_accel") v = 1.0;   // <= max_path_accel
    if (path == "safety.protective.switch_margin") v = 0.1;  // <= release_margin
    if (path == "safety.protective.release_margin") v = 0.5;
    if (path == "safety.shield.human_speed") v = 2.0;        // >= 1.6
    if (path == "safety.shield.human_speed_near") v = 2.5;   // >= 2.0
    if (path == "safety.shield.limb_speed") v = 2.0;         // >= 1.6
    if (path == "safety.shield.brake_accel") v = 0.5;        // <= stop_decel
    fields.emplace_back(path, b.integer ? std::to_string(static_cast<long>(v)) : std::to_string(v));
  }
  for (const char* m : {"M", "D", "K"}) fields.emplace_back(std::string("safety.impedance.") + m, "[2.0, 2.0, 2.0]");
  std::map<std::string, int> count;
  for (const auto& [path, value] : fields) {
    for (const auto& m : MethodScenarios()) {
      std::vector<FieldOverride> with = m.method;
      with.push_back({path, value});
      const std::string section = path.substr(0, path.find('.', 7) + 1);
      if (section == m.section) {
        // Its own method reads it: the scenario loads, and a value changed is a config changed.
        ++count[section];
        const ScenarioConfig base = LoadScenario(m.file, m.method);
        ScenarioConfig loaded;
        ASSERT_NO_THROW(loaded = LoadScenario(m.file, with)) << path << " = " << value;
        EXPECT_NE(loaded.resolved_text, base.resolved_text) << path;
        continue;
      }
      // Another method refuses the section, naming it, the method and the way out.
      try {
        LoadScenario(m.file, with);
        ADD_FAILURE() << path << " accepted under " << m.section;
      } catch (const ScenarioError& e) {
        const std::string name = section.substr(0, section.size() - 1) + ":";
        bool named = false;
        for (const std::string& p : e.problems()) {
          named = named || (p.rfind(name, 0) == 0 && p.find("read only under method:") != std::string::npos &&
                            p.find("~") != std::string::npos);
        }
        EXPECT_TRUE(named) << path << " under " << m.section << ": " << e.what();
      }
    }
  }
  EXPECT_GE(count["safety.protective."], 20);
  EXPECT_GE(count["safety.impedance."], 10);
  EXPECT_GE(count["safety.shield."], 15);
}

// The impedance section's values reach the paper's law; the protective
// layer's and the shield's reach theirs (a spot check of the walk above).
TEST(MethodFields, TheValuesReachTheirMethod) {
  const ScenarioConfig p = LoadScenario(testing::SourcePath("scenarios/paper.yaml"), {{"safety.impedance.k_r1", "7.5"}});
  EXPECT_EQ(p.controller.safety.impedance.k_r1, 7.5);
  const ScenarioConfig q = LoadScenario(testing::SourcePath("scenarios/head_on.yaml"),
                                        {{"safety.method", "protective"}, {"safety.protective.evade_speed", "0.7"}});
  EXPECT_EQ(q.controller.method, control::SafetyMethod::kProtective);
  EXPECT_EQ(q.controller.safety.protective.evade_speed, 0.7);
  const ScenarioConfig s =
      LoadScenario(testing::SourcePath("scenarios/head_on.yaml"), {{"safety.shield.reach_radius", "0.9"}});
  EXPECT_EQ(s.controller.method, control::SafetyMethod::kShield);
  EXPECT_EQ(s.controller.safety.shield.reach_radius, 0.9);
}

}  // namespace
}  // namespace safecell::scenario
