// The command-line program: exit status and outputs as a user sees them.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <fstream>

#include "tests/test_util.h"

namespace safecell::runner {
namespace {

namespace fs = std::filesystem;

struct Result {
  int status;
  std::string output;
};

Result RunCli(const std::string& args) {
  static int calls = 0;
  const fs::path log = fs::temp_directory_path() /
                       ("safecell_cli_test_" + std::to_string(getpid()) + "_" + std::to_string(calls++) + ".log");
  const std::string cmd = std::string(SAFECELL_BINARY) + " " + args + " > " + log.string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  Result r{WIFEXITED(rc) ? WEXITSTATUS(rc) : -1, testing::ReadFile(log.string())};
  fs::remove(log);
  return r;
}

std::string WriteScenario(const std::string& name, const std::string& text) {
  const fs::path dir = fs::temp_directory_path() / "safecell_cli_scenarios";
  fs::create_directories(dir);
  const fs::path p = dir / name;
  std::ofstream(p) << text;
  return p.string();
}

// The paper scenario with its asset paths made absolute, to be written elsewhere.
std::string PaperWithAbsoluteUrdf() {
  std::string y = testing::Replace(testing::ReadFile(testing::SourcePath("scenarios/paper.yaml")),
                                   "../assets/worker/smart5six_worker.urdf",
                                   testing::SourcePath("assets/worker/smart5six_worker.urdf"));
  y = testing::Replace(y, "calibration: calibration/paper_cell.json",
                       "calibration: " + testing::SourcePath("scenarios/calibration/paper_cell.json"));
  return testing::Replace(y, "meshes: ../assets/meshes", "meshes: " + testing::SourcePath("assets/meshes"));
}

TEST(Cli, UsageErrorsExitWithStatus2) {
  EXPECT_EQ(RunCli("").status, 2);
  EXPECT_EQ(RunCli("run").status, 2);
  EXPECT_EQ(RunCli("run " + testing::SourcePath("scenarios/paper.yaml")).status, 2);  // no --out
  EXPECT_EQ(RunCli("fly").status, 2);
  EXPECT_EQ(RunCli("--help").status, 0);
}

// Each verb's --help lists its own options with their types and defaults;
// a wrong option is named, with that verb's usage only.
TEST(Cli, EachVerbHasItsHelpAndAWrongOptionShowsThatVerbsUsageOnly) {
  const Result help = RunCli("run --help");
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.output.find("Usage: safecell run [OPTIONS] SCENARIO"), std::string::npos) << help.output;
  EXPECT_NE(help.output.find("--perception TEXT:{ideal,watchers}"), std::string::npos) << help.output;
  EXPECT_EQ(help.output.find("--runs"), std::string::npos) << "another verb's option: " << help.output;
  const Result sweep = RunCli("sweep --help");
  EXPECT_NE(sweep.output.find("--design TEXT:{uniform,lhs}=uniform"), std::string::npos) << sweep.output;
  const std::string paper = testing::SourcePath("scenarios/paper.yaml");
  const Result bad = RunCli("run " + paper + " --out /tmp/safecell_cli_never --speed 3");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.output.find("--speed"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("Usage: safecell run"), std::string::npos) << bad.output;
  EXPECT_EQ(bad.output.find("calibrate"), std::string::npos) << "the other verbs' usage: " << bad.output;
  EXPECT_FALSE(fs::exists("/tmp/safecell_cli_never"));
  const Result range = RunCli("run " + paper + " --out /tmp/safecell_cli_never --duration -2");
  EXPECT_EQ(range.status, 2);
  EXPECT_NE(range.output.find("--duration: '-2' is not a finite number > 0"), std::string::npos) << range.output;
  const Result design = RunCli("sweep " + paper + " --runs 2 --out /tmp/safecell_cli_never --design diagonal");
  EXPECT_EQ(design.status, 2);
  EXPECT_NE(design.output.find("--design"), std::string::npos) << design.output;
  EXPECT_EQ(RunCli("--version").status, 0);
  EXPECT_EQ(RunCli("run --version").status, 2) << "--version belongs to the program, not a verb";
}

// `safecell completion` prints a bash script that completes the verbs and each verb's options.
TEST(Cli, TheBashCompletionCompletesVerbsAndTheirOptions) {
  const Result script = RunCli("completion");
  ASSERT_EQ(script.status, 0);
  const fs::path file = fs::temp_directory_path() / ("safecell_completion_" + std::to_string(getpid()) + ".bash");
  std::ofstream(file) << script.output;
  auto complete = [&](const std::string& words, int cword) {
    const fs::path out = file.string() + ".out";
    const std::string cmd = "bash -c 'source " + file.string() + " && COMP_WORDS=(" + words + ") && COMP_CWORD=" +
                            std::to_string(cword) + " && _safecell && echo ${COMPREPLY[@]}' > " + out.string();
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    std::string text = testing::ReadFile(out.string());
    fs::remove(out);
    return text;
  };
  EXPECT_EQ(complete("safecell cal", 1), "calibrate\n");
  EXPECT_EQ(complete("safecell calibrate x --wa", 3), "--walks\n");
  EXPECT_EQ(complete("safecell run x --per", 3), "--perception\n");
  fs::remove(file);
}

TEST(Cli, ABadScenarioListsItsProblemsAndExitsWith2) {
  const auto path = WriteScenario("bad.yaml", testing::Replace(PaperWithAbsoluteUrdf(), "f_min: 3.5", "f_min: -1"));
  const fs::path out = fs::temp_directory_path() / "safecell_cli_bad";
  fs::remove_all(out);
  const Result r = RunCli("run " + path + " --out " + out.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("safety.f_min"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find(path), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  EXPECT_EQ(RunCli("validate " + path).status, 2);
  EXPECT_EQ(RunCli("run /no/such.yaml --out " + out.string()).status, 2);
}

TEST(Cli, RunWritesOutputsAndValidatePasses) {
  EXPECT_EQ(RunCli("validate " + testing::SourcePath("scenarios/paper.yaml")).status, 0);
  const fs::path out = fs::temp_directory_path() / "safecell_cli_ok";
  fs::remove_all(out);
  const Result r = RunCli("run " + testing::SourcePath("scenarios/paper.yaml") + " --out " + out.string() +
                       " --duration 2 --seed 3");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("outputs: " + out.string()), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  EXPECT_NE(testing::ReadFile((out / "summary.json").string()).find("\"seed\": 3"), std::string::npos);
  // The program that made it, with the commit it was built from (this tree is a git work tree).
  const nlohmann::json summary = nlohmann::json::parse(testing::ReadFile((out / "summary.json").string()));
  const Result version = RunCli("--version");
  ASSERT_EQ(version.status, 0);
  ASSERT_TRUE(summary["program"]["git"].is_string()) << summary["program"].dump();
  const std::string commit = summary["program"]["git"].get<std::string>();
  EXPECT_GE(commit.size(), 12u);
  EXPECT_EQ(commit.substr(0, 12).find_first_not_of("0123456789abcdef"), std::string::npos) << commit;
  EXPECT_NE(version.output.find("safecell " + summary["program"]["version"].get<std::string>() + " (commit " + commit),
            std::string::npos)
      << version.output;
  EXPECT_EQ(summary["program"]["build_type"], "Release");
}

TEST(Cli, SnapshotExportsThePosedCell) {
  const fs::path out = fs::temp_directory_path() / ("safecell_cli_snapshot_" + std::to_string(getpid()) + ".glb");
  const Result r = RunCli("snapshot " + testing::SourcePath("scenarios/paper.yaml") + " --time 8 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("49 bodies"), std::string::npos) << r.output;  // floor, 3 stations, 2 loads, 27 links, 16 parts
  EXPECT_GT(fs::file_size(out), 10000u);
  EXPECT_EQ(RunCli("snapshot " + testing::SourcePath("scenarios/paper.yaml") + " --time 8").status, 2);
  EXPECT_EQ(RunCli("snapshot " + testing::SourcePath("scenarios/paper.yaml") + " --time 500 --out " + out.string()).status, 2);
  fs::remove(out);
}

TEST(Cli, RenderWritesEachWatchersImages) {
  const fs::path out = fs::temp_directory_path() / ("safecell_cli_render_" + std::to_string(getpid()));
  fs::remove_all(out);
  const Result r = RunCli("render " + testing::SourcePath("scenarios/paper.yaml") + " --out " + out.string() + " --times 1,2");
  ASSERT_EQ(r.status, 0) << r.output;
  for (const char* cam : {"wa1", "wa2"}) {
    for (const char* kind : {"", "_mask", "_depth", "_overlay"}) {
      EXPECT_TRUE(fs::exists(out / (std::string(cam) + "_t1.00" + kind + ".png"))) << cam << kind;
    }
  }
  EXPECT_EQ(RunCli("render " + testing::SourcePath("scenarios/paper.yaml") + " --out " + out.string()).status, 2);
  // One second of video per watcher (30 frames, MJPG).
  const Result v = RunCli("render " + testing::SourcePath("scenarios/paper.yaml") + " --out " + out.string() +
                          " --video --duration 1");
  ASSERT_EQ(v.status, 0) << v.output;
  EXPECT_GT(fs::file_size(out / "wa1.avi"), 10000u);
  EXPECT_GT(fs::file_size(out / "wa2.avi"), 10000u);
  fs::remove_all(out);
}

// A run that dies leaves nothing that looks complete, and destroys
// nothing: the earlier run's outputs in --out are untouched, and this run's
// partial files stay *.part in the partial folder beside it, which the
// message names.
TEST(Cli, ADivergingRunLeavesNoCompleteLookingOutputsAndKeepsTheEarlierOnes) {
  std::string y = PaperWithAbsoluteUrdf();
  y = testing::Replace(y, "time_step: 0.001", "time_step: 0.01");
  y = testing::Replace(y, "period: 0.001", "period: 0.01");
  y = testing::Replace(y, "k_o: 20.0", "k_o: 100000.0");  // explicit Euler far past its stability limit
  const auto path = WriteScenario("diverging.yaml", y);
  const fs::path out = fs::temp_directory_path() / "safecell_cli_diverging";
  fs::remove_all(out);
  fs::create_directories(out);
  std::ofstream(out / "summary.json") << "{\"earlier\": true}";  // from an earlier run
  const Result r = RunCli("run " + path + " --out " + out.string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("not finite"), std::string::npos) << r.output;
  EXPECT_EQ(testing::ReadFile((out / "summary.json").string()), "{\"earlier\": true}");
  EXPECT_FALSE(fs::exists(out / "timeseries.csv"));
  const fs::path partial = out.parent_path() / (".safecell_cli_diverging.partial-");
  bool found = false;
  for (const auto& e : fs::directory_iterator(out.parent_path())) {
    const std::string n = e.path().filename().string();
    if (n.rfind(".safecell_cli_diverging.partial-", 0) != 0) continue;
    found = true;
    EXPECT_NE(r.output.find(n), std::string::npos) << "the message names the partial folder: " << r.output;
    EXPECT_TRUE(fs::exists(e.path() / "timeseries.csv.part"));
    EXPECT_TRUE(fs::exists(e.path() / "events.csv.part"));
    EXPECT_FALSE(fs::exists(e.path() / "summary.json"));
    fs::remove_all(e.path());
  }
  EXPECT_TRUE(found) << partial;
  fs::remove_all(out);
}

// Fake complete results from absurd durations: refused (exit 2) before
// anything runs, and nothing written.
TEST(Cli, AnAbsurdDurationIsRefusedNotRunAsZeroTicks) {
  const std::string paper = testing::SourcePath("scenarios/paper.yaml");
  const fs::path out = fs::temp_directory_path() / ("safecell_cli_duration_" + std::to_string(getpid()));
  fs::remove_all(out);
  for (const char* d : {"inf", "nan", "1e300", "86401", "-1"}) {
    const Result r = RunCli("run " + paper + " --out " + out.string() + " --duration " + d);
    EXPECT_EQ(r.status, 2) << d << ": " << r.output;
    EXPECT_NE(r.output.find("duration"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out)) << d;
  }
  const fs::path render = fs::temp_directory_path() / ("safecell_cli_video_" + std::to_string(getpid()));
  const Result v = RunCli("render " + paper + " --out " + render.string() + " --video --duration 1e300");
  EXPECT_EQ(v.status, 2) << v.output;
  // --times beyond the video's end would be dropped: refused instead.
  const Result t = RunCli("render " + paper + " --out " + render.string() + " --video --duration 1 --times 0.5,5");
  EXPECT_EQ(t.status, 2) << t.output;
  EXPECT_NE(t.output.find("video's"), std::string::npos) << t.output;
  fs::remove_all(render);
}

// A rerun into the same --out: a failing one (a base that cannot reach its
// grasp: exit 2) leaves the earlier complete outputs as they were; a
// succeeding one replaces them whole (no stale file of the earlier run), and
// leaves no partial folder behind.
TEST(Cli, ARerunKeepsTheEarlierOutputsUntilTheNewOnesAreComplete) {
  const fs::path out = fs::temp_directory_path() / ("safecell_cli_rerun_" + std::to_string(getpid()));
  fs::remove_all(out);
  const std::string paper = testing::SourcePath("scenarios/paper.yaml");
  ASSERT_EQ(RunCli("run " + paper + " --out " + out.string() + " --duration 0.5 --seed 3").status, 0);
  const std::string first = testing::ReadFile((out / "summary.json").string());
  std::ofstream(out / "report.html") << "an earlier report";
  const auto unreachable = WriteScenario(
      "unreachable.yaml", testing::Replace(PaperWithAbsoluteUrdf(), "base_start: [-3.0, 3.25]", "base_start: [-3.0, 9.0]"));
  const Result bad = RunCli("run " + unreachable + " --out " + out.string() + " --duration 0.5");
  EXPECT_EQ(bad.status, 2) << bad.output;
  EXPECT_EQ(testing::ReadFile((out / "summary.json").string()), first);
  ASSERT_EQ(RunCli("run " + paper + " --out " + out.string() + " --duration 0.5 --seed 4").status, 0);
  EXPECT_NE(testing::ReadFile((out / "summary.json").string()).find("\"seed\": 4"), std::string::npos);
  EXPECT_FALSE(fs::exists(out / "report.html")) << "a stale file of the earlier run survived";
  EXPECT_TRUE(fs::exists(out / ".safecell-run"));
  for (const auto& e : fs::directory_iterator(out.parent_path())) {
    EXPECT_EQ(e.path().filename().string().find(out.filename().string() + ".partial-"), std::string::npos)
        << e.path();
  }
  fs::remove_all(out);
}

// --out that exists and is not a run's folder is refused before anything
// runs (exit 2), and left as it was.
TEST(Cli, ARunRefusesAnOutFolderThatIsNotARunsFolder) {
  const fs::path out = fs::temp_directory_path() / ("safecell_cli_notarun_" + std::to_string(getpid()));
  fs::remove_all(out);
  fs::create_directories(out);
  std::ofstream(out / "thesis.tex") << "years of work";
  const Result r = RunCli("run " + testing::SourcePath("scenarios/paper.yaml") + " --out " + out.string() +
                          " --duration 0.5");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("not a safecell run's folder"), std::string::npos) << r.output;
  EXPECT_EQ(testing::ReadFile((out / "thesis.tex").string()), "years of work");
  EXPECT_EQ(std::distance(fs::directory_iterator(out), fs::directory_iterator()), 1);
  const fs::path file = out / "thesis.tex";
  EXPECT_EQ(RunCli("run " + testing::SourcePath("scenarios/paper.yaml") + " --out " + file.string() +
                   " --duration 0.5").status,
            2);
  fs::remove_all(out);
}

// A killed run's event log is readable: events are flushed as they happen.
TEST(Cli, AKilledRunLeavesItsEventLogReadable) {
  const fs::path out = fs::temp_directory_path() / ("safecell_cli_killed_" + std::to_string(getpid()));
  fs::remove_all(out);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const std::string paper = testing::SourcePath("scenarios/paper.yaml");
    const std::string o = out.string();
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    execl(SAFECELL_BINARY, SAFECELL_BINARY, "run", paper.c_str(), "--out", o.c_str(), "--perception", "ideal",
          static_cast<char*>(nullptr));
    _exit(127);
  }
  const fs::path events = out.parent_path() / ("." + out.filename().string() + ".partial-" + std::to_string(child)) /
                          "events.csv.part";
  // Wait for the run's first events (the gain condition at t = 0, the first
  // transitions within 10 s simulated), then kill it.
  std::string text;
  for (int i = 0; i < 600; ++i) {
    usleep(100000);
    if (fs::exists(events)) text = testing::ReadFile(events.string());
    if (std::count(text.begin(), text.end(), '\n') >= 3) break;
  }
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  ASSERT_GE(std::count(text.begin(), text.end(), '\n'), 3) << "no events flushed: " << text;
  text = testing::ReadFile(events.string());
  EXPECT_EQ(text.rfind("t,kind,detail\n", 0), 0u) << text;
  EXPECT_EQ(text.back(), '\n') << "the last line is whole";
  EXPECT_NE(text.find("gain_condition"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  fs::remove_all(events.parent_path());
  fs::remove_all(out);
}

}  // namespace
}  // namespace safecell::runner

#include "runner/run_folder.h"
#include "twin/mesh_io.h"

namespace safecell::runner {
namespace {

// A short write (the disk full): the writer checks its stream when it
// commits and throws instead of renaming a truncated file into place.
// (/dev/full answers every write with ENOSPC.)
TEST(RunFolder, AShortWriteIsAnErrorNotATruncatedFile) {
  const fs::path dir = fs::temp_directory_path() / ("safecell_full_" + std::to_string(getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  fs::create_symlink("/dev/full", dir / "summary.json.part");
  StagedFile f(dir, "summary.json");
  f.out() << std::string(1 << 16, 'x');
  EXPECT_THROW(f.Commit(), std::runtime_error);
  EXPECT_FALSE(fs::exists(dir / "summary.json"));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace safecell::runner

namespace safecell::runner {
namespace {

// Silent truncation: a video on a full disk (/dev/full behind its name) is
// an error (exit 1), not exit 0 with a cut file: each video is read back.
TEST(Cli, AVideoThatCannotBeWrittenWholeIsAnError) {
  const fs::path out = fs::temp_directory_path() / ("safecell_cli_fullvideo_" + std::to_string(getpid()));
  fs::remove_all(out);
  fs::create_directories(out);
  fs::create_symlink("/dev/full", out / "wa1.avi");
  const Result r = RunCli("render " + testing::SourcePath("scenarios/paper.yaml") + " --out " + out.string() +
                          " --video --duration 0.2");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("reads back"), std::string::npos) << r.output;
  fs::remove_all(out);
}

// Snapshots: a .gltf names its buffer by the final name (not NAME.part.bin),
// a path without an extension is refused by what it lacks, and a truncated
// export reads back short (what the snapshot checks before it renames).
TEST(Cli, SnapshotsNameTheirBufferAndRefuseAPathWithoutExtension) {
  const fs::path dir = fs::temp_directory_path() / ("safecell_cli_gltf_" + std::to_string(getpid()));
  fs::remove_all(dir);
  const std::string paper = testing::SourcePath("scenarios/paper.yaml");
  ASSERT_EQ(RunCli("snapshot " + paper + " --time 1 --out " + (dir / "cell.gltf").string()).status, 0);
  const std::string gltf = testing::ReadFile((dir / "cell.gltf").string());
  EXPECT_NE(gltf.find("\"uri\": \"cell.bin\""), std::string::npos);
  EXPECT_EQ(gltf.find(".part"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "cell.bin"));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator()), 2) << "no partial folder left";
  const Result noext = RunCli("snapshot " + paper + " --time 1 --out " + (dir / "cell").string());
  EXPECT_EQ(noext.status, 2);
  EXPECT_NE(noext.output.find("needs one of the extensions"), std::string::npos) << noext.output;
  EXPECT_EQ(noext.output.find(".part"), std::string::npos) << noext.output;
  // A truncated .glb reads back with fewer triangles (or none).
  ASSERT_EQ(RunCli("snapshot " + paper + " --time 1 --out " + (dir / "cell.glb").string()).status, 0);
  const long whole = twin::CountTrianglesInFile((dir / "cell.glb").string());
  EXPECT_EQ(whole, 8364);
  fs::resize_file(dir / "cell.glb", fs::file_size(dir / "cell.glb") / 2);
  EXPECT_NE(twin::CountTrianglesInFile((dir / "cell.glb").string()), whole);
  fs::remove_all(dir);
}

TEST(Cli, ConfigPrintsTheScenarioAsItRunsWithEverySetApplied) {
  const std::string paper = testing::SourcePath("scenarios/paper.yaml");
  const Result r = RunCli("config " + paper + " --set seed=9 --set 'operator.script[5].speed=1.4'");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("\nseed: 9\n"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("{walk_to: bs2, speed: 1.4}"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("urdf: " + testing::SourcePath("assets/worker/smart5six_worker.urdf")), std::string::npos);
  // What config prints is a scenario: it validates as it is.
  const std::string resolved = WriteScenario("resolved.yaml", r.output);
  EXPECT_EQ(RunCli("validate " + resolved).status, 0);
  // A wrong path is exit 2 naming it and the keys valid at that level, on every command.
  for (const char* cmd : {"config", "validate", "run"}) {
    const Result bad = RunCli(std::string(cmd) + " " + paper + " --set network.dropprob=0.1" +
                              (std::string(cmd) == "run" ? " --out /tmp/safecell_cli_never" : ""));
    EXPECT_EQ(bad.status, 2) << cmd << ": " << bad.output;
    EXPECT_NE(bad.output.find("network.dropprob"), std::string::npos) << bad.output;
    EXPECT_NE(bad.output.find("drop_probability"), std::string::npos) << bad.output;
  }
  EXPECT_EQ(RunCli("config " + paper + " --set nonsense").status, 2);
  EXPECT_FALSE(fs::exists("/tmp/safecell_cli_never"));
}

}  // namespace
}  // namespace safecell::runner
