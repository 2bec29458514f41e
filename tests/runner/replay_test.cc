// `safecell replay` (apps/runner/replay.h): the run simulated again from its
// own folder is the recorded run (every timeseries row equal), its glTF
// keyframes are the world's poses at their ticks, the markers are where and
// when the run says, and a folder the replay cannot trust is refused.
#include <gtest/gtest.h>

#include <assimp/Importer.hpp>
#include <assimp/scene.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>

#include "runner/replay.h"
#include "runner/run.h"
#include "scenario/scenario.h"
#include "sim/cell_simulation.h"
#include "tests/test_util.h"

namespace safecell::runner {
namespace {

namespace fs = std::filesystem;


scenario::ScenarioConfig Paper(double duration) {
  return scenario::LoadScenario(testing::SourcePath("scenarios/paper.yaml"),
                                {{"duration", std::to_string(duration)}, {"perception.mode", "ideal"}});
}

// A scene read back; its first animation's channel of `node`.
const aiNodeAnim* Channel(const aiScene* scene, const std::string& node) {
  if (!scene || scene->mNumAnimations == 0) return nullptr;
  const aiAnimation* a = scene->mAnimations[0];
  for (unsigned i = 0; i < a->mNumChannels; ++i) {
    if (node == a->mChannels[i]->mNodeName.C_Str()) return a->mChannels[i];
  }
  return nullptr;
}

// assimp's glTF importer gives key times in its own ticks (ms).
double TicksPerSecond(const aiScene* scene) {
  const double tps = scene->mAnimations[0]->mTicksPerSecond;
  return tps > 0.0 ? tps : 1.0;
}

long CsvRows(const fs::path& p) {
  std::ifstream in(p);
  long n = -1;  // the header
  for (std::string line; std::getline(in, line);) n += line.empty() ? 0 : 1;
  return n;
}

class ReplayPaper : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new fs::path(testing::FreshTempDir("replay_paper"));
    RunOptions opt;
    opt.out_dir = (*dir_ / "run").string();
    RunScenario(Paper(8.0), opt);  // she steps towards the load at about 6 s
  }
  static void TearDownTestSuite() {
    fs::remove_all(*dir_);
    delete dir_;
  }
  static fs::path* dir_;
};
fs::path* ReplayPaper::dir_ = nullptr;

TEST_F(ReplayPaper, EveryRowOfTheRecordedRunIsReplayedAndEveryBodyKeyedAtEachFrame) {
  ReplayRequest req;
  req.run_dir = (*dir_ / "run").string();
  req.out = (*dir_ / "out" / "replay.glb").string();
  req.rate = 25.0;
  const ReplayInfo info = WriteReplay(req);
  EXPECT_EQ(info.rows_checked, CsvRows(*dir_ / "run" / "timeseries.csv"));
  // 25 frames/s at 1 kHz: every 40 ticks, 8 s: 201 frames (0 and 8 s included).
  EXPECT_DOUBLE_EQ(info.rate, 25.0);
  EXPECT_EQ(info.frames, 201);
  EXPECT_NEAR(info.duration, 8.0, 1e-9);
  EXPECT_TRUE(fs::is_regular_file(info.glb_path));
  EXPECT_TRUE(fs::is_regular_file(*dir_ / "out" / "replay.html"));
  for (const auto& e : fs::directory_iterator(*dir_ / "out")) {  // nothing staged left behind
    EXPECT_EQ(e.path().filename().string().find("partial"), std::string::npos) << e.path();
  }

  // The file's keyframes against an independent simulation of the same
  // scenario, posed at frame k's tick (float32 in the file: 1e-5 m).
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(info.glb_path, 0);
  ASSERT_NE(scene, nullptr) << importer.GetErrorString();
  ASSERT_EQ(scene->mNumAnimations, 1u);
  EXPECT_EQ(static_cast<int>(scene->mAnimations[0]->mNumChannels), info.animated);
  control::NullEventSink events;
  const auto config = Paper(8.0);
  sim::CellSimulation sim(config, config.seed, &events);
  std::map<std::string, int> checked;
  for (long tick = 0, frame = 0; tick <= 8000; ++tick) {
    sim.Evaluate();
    if (tick % 40 == 0) {
      sim.PoseWorld();
      for (const auto& b : sim.world()->bodies()) {
        const aiNodeAnim* ch = Channel(scene, b.name);
        if (!ch) continue;
        ASSERT_EQ(ch->mNumPositionKeys, 201u) << b.name;
        const aiVectorKey& pk = ch->mPositionKeys[frame];
        const aiQuatKey& qk = ch->mRotationKeys[frame];
        EXPECT_NEAR(pk.mTime / TicksPerSecond(scene), sim.time(), 1e-6) << b.name;
        const Eigen::Vector3d p(pk.mValue.x, pk.mValue.y, pk.mValue.z);
        EXPECT_LT((p - b.X_WB.translation()).norm(), 1e-5) << b.name << " at t = " << sim.time();
        const Eigen::Quaterniond q(qk.mValue.w, qk.mValue.x, qk.mValue.y, qk.mValue.z);
        EXPECT_LT(q.angularDistance(Eigen::Quaterniond(b.X_WB.rotation())), 1e-5) << b.name;
        ++checked[b.name];
      }
      ++frame;
    }
    if (tick < 8000) sim.Advance();
  }
  // The robots' links, the loads they carry and her body parts are animated.
  for (const char* body : {"wo1/tool", "wo2/base_link", "wo3/forearm", "chest", "hand_r", "foot_l"}) {
    EXPECT_EQ(checked[body], 201) << body;
  }
  // The estimate's node and the minimum-clearance marker are there.
  EXPECT_NE(Channel(scene, "estimate: operator"), nullptr);
  ASSERT_EQ(info.markers.size(), 1u);
  EXPECT_EQ(info.markers[0].name.rfind("marker: minimum human clearance", 0), 0u) << info.markers[0].name;
}

TEST_F(ReplayPaper, ARunThatReplaysDifferentlyIsRefusedNamingTheRowAndColumn) {
  const fs::path copy = *dir_ / "tampered";
  fs::remove_all(copy);
  fs::copy(*dir_ / "run", copy);
  // Row 201 (t = 2.000 s): its f column changed by one digit.
  std::ifstream in(copy / "timeseries.csv");
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  in.close();
  ASSERT_GT(lines.size(), 202u);
  std::vector<std::string> fields;
  {
    std::stringstream ss(lines[201]);
    for (std::string f; std::getline(ss, f, ',');) fields.push_back(f);
  }
  ASSERT_EQ(fields[0], "2.000");
  fields[7] = fields[7] == "1" ? "2" : "1";  // column 8: f
  std::string row;
  for (size_t i = 0; i < fields.size(); ++i) row += (i ? "," : "") + fields[i];
  lines[201] = row;
  std::ofstream outf(copy / "timeseries.csv");
  for (const auto& l : lines) outf << l << '\n';
  outf.close();
  ReplayRequest req;
  req.run_dir = copy.string();
  req.out = (*dir_ / "tampered_out" / "replay.glb").string();
  try {
    WriteReplay(req);
    FAIL() << "a tampered log replayed";
  } catch (const ReplayError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("t = 2.000 s"), std::string::npos) << m;
    EXPECT_NE(m.find("f: recorded"), std::string::npos) << m;
  }
  EXPECT_FALSE(fs::exists(req.out));  // nothing written
}

TEST_F(ReplayPaper, BadRequestsAreRefusedWithTheFix) {
  auto refused = [&](ReplayRequest req, const std::string& says) {
    try {
      WriteReplay(req);
      ADD_FAILURE() << "accepted: " << req.run_dir << " -> " << req.out;
    } catch (const ReplayError& e) {
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  };
  const std::string run = (*dir_ / "run").string(), out = (*dir_ / "bad" / "r.glb").string();
  refused({(*dir_ / "nowhere").string(), out}, "is not a folder");
  refused({(*dir_).string(), out}, "no summary.json");
  refused({run, (*dir_ / "bad" / "r.gltf").string()}, "must end in .glb");
  refused({run, out, 2000.0}, "faster than the run's ticks");
  refused({run, out, -1.0}, "--rate");
  EXPECT_FALSE(fs::exists(*dir_ / "bad" / "r.glb"));
}

// A formation without its safety layer drives into her: every critical
// contact of events.csv is a marker, shown around its moment only.
TEST(Replay, EachCriticalContactIsAMarkerShownAtItsMoment) {
  const fs::path dir = testing::FreshTempDir("replay_critical");
  RunOptions opt;
  opt.out_dir = (dir / "run").string();
  RunScenario(scenario::LoadScenario(testing::SourcePath("tests/scenarios/stands_on_path_layer_off.yaml"),
                                     {{"duration", "22"}}),
              opt);
  long critical = 0;
  for (const auto& e : testing::ReadEvents(opt.out_dir + "/events.csv")) {
    critical += e.kind == "contact_critical" ||
                ((e.kind == "contact_robot-human" || e.kind == "contact_load-human") &&
                 e.detail.find("critical:") != std::string::npos);
  }
  ASSERT_GT(critical, 0);
  ReplayRequest req;
  req.run_dir = opt.out_dir;
  req.out = (dir / "replay.glb").string();
  req.html = false;
  const ReplayInfo info = WriteReplay(req);
  EXPECT_FALSE(fs::exists(dir / "replay.html"));
  ASSERT_EQ(static_cast<long>(info.markers.size()), critical + 1);  // + the minimum clearance
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(info.glb_path, 0);
  ASSERT_NE(scene, nullptr);
  for (const ReplayMarker& m : info.markers) {
    const aiNodeAnim* ch = Channel(scene, m.name);
    ASSERT_NE(ch, nullptr) << m.name;
    // Scale 1 at keys within a second of its moment, 0 at keys beyond a frame outside it.
    for (unsigned k = 0; k < ch->mNumScalingKeys; ++k) {
      const double t = ch->mScalingKeys[k].mTime / TicksPerSecond(scene), s = ch->mScalingKeys[k].mValue.x;
      if (std::abs(t - m.t) <= 1.0 - 1e-6) {
        EXPECT_EQ(s, 1.0) << m.name << " at " << t;
      }
      if (std::abs(t - m.t) >= 1.0 + 0.05) {
        EXPECT_EQ(s, 0.0) << m.name << " at " << t;
      }
    }
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace safecell::runner
