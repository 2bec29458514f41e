#include "runner/replay.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <unistd.h>

#include "runner/run_folder.h"
#include "runner/timeseries.h"
#include "sim/cell_simulation.h"
#include "twin/mesh_io.h"
#include "twin/shape_builder.h"
#include "validation/run_reader.h"
#include "validation/summary_keys.h"

#ifndef SAFECELL_THREE_JS_DIR
#define SAFECELL_THREE_JS_DIR "/usr/share/javascript/three"
#endif

namespace safecell::runner {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// How long a marker is shown on either side of its moment, s.
constexpr double kMarkerWindow = 1.0;
const Eigen::Vector3d kMarkerRgb(0.9, 0.1, 0.1), kEstimateRgb(0.1, 0.35, 0.95);

std::string ReadText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (!line.empty()) out.push_back(line);
  }
  return out;
}

std::string Fixed(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*f", digits, v);
  return buf;
}

// The first field where two timeseries rows differ, as "column: recorded A, replayed B".
std::string FirstDifference(const std::vector<std::string>& header, const std::string& recorded,
                            const std::string& replayed) {
  const auto a = validation::SplitCsvLine(recorded), b = validation::SplitCsvLine(replayed);
  for (size_t i = 0; i < std::max(a.size(), b.size()); ++i) {
    const std::string fa = i < a.size() ? a[i] : "(none)", fb = i < b.size() ? b[i] : "(none)";
    if (fa != fb) return (i < header.size() ? header[i] : "column " + std::to_string(i)) + ": recorded " + fa +
                         ", replayed " + fb;
  }
  return "the rows differ";
}

// A position "at (x, y, z)" in an event's detail (the world's contact events).
std::optional<Eigen::Vector3d> PointIn(const std::string& detail) {
  const size_t at = detail.find(" at (");
  if (at == std::string::npos) return std::nullopt;
  double x, y, z;
  if (std::sscanf(detail.c_str() + at, " at (%lf, %lf, %lf)", &x, &y, &z) != 3) return std::nullopt;
  return Eigen::Vector3d(x, y, z);
}

struct Frames {
  std::vector<double> t;
  std::vector<std::vector<Eigen::Isometry3d>> X_WB;  // per frame, per world body
  std::vector<std::vector<std::optional<Eigen::Vector3d>>> estimate;  // per frame, per person
};

// The body's index among the world's, by name; -1 when absent.
int BodyIndex(const twin::CellWorld& world, const std::string& name) {
  const auto& bodies = world.bodies();
  for (size_t i = 0; i < bodies.size(); ++i) {
    if (bodies[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

// Hidden, then shown within the marker window around t_mark, then hidden:
// keys at the run's ends and at the window's edges, each edge a ramp of one
// frame (`frame` s) between scale 0 and 1.
void MarkerKeys(double t_mark, double t_end, double frame, twin::AnimatedBody* m) {
  const double on = std::max(0.0, t_mark - kMarkerWindow), off = std::min(t_end, t_mark + kMarkerWindow);
  std::vector<std::pair<double, bool>> keys = {{0.0, on <= 0.0}};
  if (on > 0.0) keys.insert(keys.end(), {{std::max(on - frame, frame / 2), false}, {on, true}});
  if (off < t_end) keys.insert(keys.end(), {{off, true}, {std::min(off + frame, t_end - frame / 2), false}});
  keys.push_back({t_end, off >= t_end});
  for (const auto& [t, shown] : keys) {
    if (!m->t.empty() && !(t > m->t.back())) continue;  // strictly increasing times
    m->t.push_back(t);
    m->visible.push_back(shown);
    m->p_WB.push_back(Eigen::Vector3d::Zero());
    m->q_WB.push_back(Eigen::Quaterniond::Identity());
  }
}

twin::AnimatedBody MarkerBody(const std::string& name, const std::vector<Eigen::Vector3d>& points,
                              const std::vector<double>& t, double t_mark) {
  const double frame = t.size() > 1 ? t[1] - t[0] : 0.0;
  twin::AnimatedBody m;
  m.name = name;
  for (size_t i = 0; i < points.size(); ++i) {
    m.parts.push_back({twin::MakeEllipsoid("point" + std::to_string(i), Eigen::Vector3d::Constant(0.05),
                                           Eigen::Isometry3d(Eigen::Translation3d(points[i])), 12, 8),
                       kMarkerRgb});
  }
  if (points.size() == 2 && (points[1] - points[0]).norm() > 1e-3) {
    m.parts.push_back({twin::MakeCylinder("segment", points[0], points[1], 0.012, 0.012, 8), kMarkerRgb});
  }
  MarkerKeys(t_mark, t.back(), frame, &m);
  return m;
}

}  // namespace

ReplayInfo WriteReplay(const ReplayRequest& req) {
  const fs::path dir(req.run_dir), out(req.out);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) {
    throw ReplayError("replay: '" + req.run_dir + "' is not a folder; give a finished run's folder (safecell run --out DIR)");
  }
  if (!fs::is_regular_file(dir / "summary.json", ec)) {
    throw ReplayError("replay: '" + req.run_dir + "' has no summary.json: not a finished run (a run writes it last)");
  }
  if (!fs::is_regular_file(dir / "scenario.resolved.yaml", ec)) {
    throw ReplayError("replay: '" + req.run_dir + "' has no scenario.resolved.yaml (written by every run since the "
                      "resolved scenario was recorded); run the scenario again");
  }
  if (out.extension() != ".glb") {
    throw ReplayError("replay: --out '" + req.out + "' must end in .glb (one binary glTF 2.0 file)");
  }
  if (!(std::isfinite(req.rate) && req.rate > 0.0)) {
    throw ReplayError("replay: --rate must be a number of frames per second > 0");
  }
  json summary;
  try {
    summary = json::parse(ReadText(dir / "summary.json"));
  } catch (const json::exception& e) {
    throw ReplayError("replay: '" + (dir / "summary.json").string() + "' is not valid JSON (" + e.what() +
                      "); run the scenario again");
  }
  auto number = [&](const json& j, const char* what) -> double {
    if (!j.is_number()) {
      throw ReplayError("replay: summary.json has no number '" + std::string(what) + "'; run the scenario again");
    }
    return j.get<double>();
  };
  namespace k = validation::summary_keys;
  const double duration = number(summary.value(k::kDurationS, json()), k::kDurationS);
  if (!summary.value(k::kSeed, json()).is_number_unsigned()) {
    throw ReplayError("replay: summary.json has no seed; run the scenario again");
  }
  const auto seed = summary[k::kSeed].get<std::uint64_t>();
  const std::string mode = summary.value(k::kPerception, json::object()).value(k::perception::kMode, std::string());

  const fs::path resolved = dir / "scenario.resolved.yaml";
  scenario::ScenarioConfig config =
      scenario::LoadScenarioFromString(ReadText(resolved), resolved.string(), dir.string());
  config.duration = duration;
  if (const auto parsed = scenario::ParsePerceptionMode(mode)) config.perception.mode = *parsed;
  config.world_enabled = true;  // the bodies to animate (the world only observes: the run is the same)
  if (!(req.rate <= 1.0 / config.time_step)) {
    throw ReplayError("replay: --rate " + Fixed(req.rate, 1) + " is faster than the run's ticks (" +
                      Fixed(1.0 / config.time_step, 0) + " per second)");
  }

  // The recorded log, compared row by row with the replay's.
  const std::vector<std::string> recorded = Lines(ReadText(dir / "timeseries.csv"));
  const std::vector<std::string> header =
      recorded.empty() ? std::vector<std::string>{} : validation::SplitCsvLine(recorded.front());

  control::NullEventSink events;
  sim::CellSimulation sim(config, seed, &events);
  const long n_ticks = std::lround(config.duration / config.time_step);
  const long log_every = std::max(1L, std::lround(config.log_period / config.time_step));
  const long stride = std::max(1L, std::lround(1.0 / (req.rate * config.time_step)));
  ReplayInfo info;
  info.rate = 1.0 / (static_cast<double>(stride) * config.time_step);
  Frames frames;
  size_t row = 1;
  if (!recorded.empty() && recorded.front() != TimeseriesHeader(sim)) {
    throw ReplayError("replay: the columns of '" + (dir / "timeseries.csv").string() + "' are not this build's; "
                      "the run was made by another version of safecell: run the scenario again");
  }
  for (long k = 0; k <= n_ticks; ++k) {
    sim.Evaluate();
    if (!recorded.empty() && k % log_every == 0) {
      std::ostringstream line;
      WriteTimeseriesRow(line, sim, sim.TaskError());
      std::string replayed = line.str();
      while (!replayed.empty() && (replayed.back() == '\n' || replayed.back() == '\r')) replayed.pop_back();
      if (row >= recorded.size() || recorded[row] != replayed) {
        const std::string program = summary.value(validation::summary_keys::kProgram, json::object()).dump();
        throw ReplayError("replay: the run replays differently from its timeseries.csv at t = " +
                          Fixed(sim.time(), 3) + " s (" +
                          (row >= recorded.size() ? std::string("the recorded log ends there")
                                                  : FirstDifference(header, recorded[row], replayed)) +
                          "): it was made by another build (summary.json program: " + program +
                          "); run the scenario again with this one");
      }
      ++row;
      ++info.rows_checked;
    }
    if (k % stride == 0 || k == n_ticks) {
      sim.PoseWorld();
      frames.t.push_back(sim.time());
      std::vector<Eigen::Isometry3d> poses;
      for (const auto& b : sim.world()->bodies()) poses.push_back(b.X_WB);
      frames.X_WB.push_back(std::move(poses));
      std::vector<std::optional<Eigen::Vector3d>> est;
      for (int p = 0; p < sim.num_persons(); ++p) {
        const auto& e = sim.scoring().estimate_of_person(p);
        est.push_back(e.valid ? std::optional<Eigen::Vector3d>(e.p_WO) : std::nullopt);
      }
      frames.estimate.push_back(std::move(est));
    }
    if (k == n_ticks) break;
    sim.Advance();
  }
  info.duration = sim.time();
  info.frames = static_cast<long>(frames.t.size());

  // The world's bodies: animated where they move, fixed where they do not.
  const twin::CellWorld& world = *sim.world();
  std::vector<twin::AnimatedBody> bodies;
  std::set<std::string> names;
  for (size_t i = 0; i < world.bodies().size(); ++i) {
    const twin::WorldBody& wb = world.bodies()[i];
    twin::AnimatedBody b;
    b.name = wb.name;
    for (int n = 2; !names.insert(b.name).second; ++n) b.name = wb.name + "#" + std::to_string(n);
    for (const auto& part : wb.mesh.parts) {
      b.parts.push_back({part, wb.rgb});
      info.triangles += static_cast<long>(part.triangles.size());
    }
    bool moves = false;
    for (const auto& f : frames.X_WB) moves = moves || !f[i].isApprox(frames.X_WB.front()[i], 1e-12);
    if (moves) {
      b.t = frames.t;
      for (const auto& f : frames.X_WB) {
        b.p_WB.push_back(f[i].translation());
        b.q_WB.push_back(Eigen::Quaterniond(f[i].rotation()).normalized());
      }
    } else {
      b.X_WB = frames.X_WB.front()[i];
    }
    bodies.push_back(std::move(b));
  }
  // The leader's estimate of each person's chest, while it has one.
  for (int p = 0; p < sim.num_persons(); ++p) {
    twin::AnimatedBody e;
    const std::string who = p < static_cast<int>(config.persons.size()) ? config.persons[p].name : std::to_string(p);
    e.name = "estimate: " + who;
    e.parts.push_back({twin::MakeEllipsoid("chest", Eigen::Vector3d::Constant(0.07), Eigen::Isometry3d::Identity(), 12, 8),
                       kEstimateRgb});
    e.t = frames.t;
    Eigen::Vector3d last = Eigen::Vector3d::Zero();
    for (const auto& f : frames.estimate) {
      if (f[static_cast<size_t>(p)]) last = *f[static_cast<size_t>(p)];
      e.p_WB.push_back(last);
      e.q_WB.push_back(Eigen::Quaterniond::Identity());
      e.visible.push_back(f[static_cast<size_t>(p)].has_value());
    }
    bodies.push_back(std::move(e));
  }

  // Markers: the minimum human clearance, and each critical contact.
  namespace ck = validation::summary_keys::clearance;
  const json clearance = summary.value(validation::summary_keys::kClearance, json::object());
  if (clearance.value(ck::kMinHumanM, json()).is_number() && clearance.value(ck::kMinHumanTS, json()).is_number()) {
    const double t_min = clearance[ck::kMinHumanTS].get<double>();
    std::vector<Eigen::Vector3d> witnesses;
    for (const char* key : {"min_human_witness_robot", "min_human_witness_human"}) {
      const json w = clearance.value(key, json());
      if (w.is_array() && w.size() == 3 && w[0].is_number() && w[1].is_number() && w[2].is_number()) {
        witnesses.emplace_back(w[0].get<double>(), w[1].get<double>(), w[2].get<double>());
      }
    }
    std::string pair;
    const json pj = clearance.value(ck::kMinHumanPair, json());
    if (pj.is_array() && pj.size() == 2 && pj[0].is_string() && pj[1].is_string()) {
      pair = " (" + pj[0].get<std::string>() + " - " + pj[1].get<std::string>() + ")";
    }
    if (!witnesses.empty()) {
      const std::string name = "marker: minimum human clearance " + Fixed(clearance[ck::kMinHumanM].get<double>(), 3) +
                               " m" + pair + " at t = " + Fixed(t_min, 2) + " s";
      bodies.push_back(MarkerBody(name, witnesses, frames.t, t_min));
      info.markers.push_back({name, t_min});
    }
  }
  const validation::CsvTable ev = validation::ReadCsv(dir / "events.csv");
  const int c_t = ev.Find("t"), c_kind = ev.Find("kind"), c_detail = ev.Find("detail");
  for (size_t r = 0; c_t >= 0 && c_kind >= 0 && c_detail >= 0 && r < ev.rows.size(); ++r) {
    const std::string& kind = ev.Field(r, c_kind);
    const std::string& detail = ev.Field(r, c_detail);
    const bool critical = kind == "contact_critical" ||
                          ((kind == "contact_robot-human" || kind == "contact_load-human") &&
                           detail.find("critical:") != std::string::npos);
    if (!critical) continue;
    const double t = std::strtod(ev.Field(r, c_t).c_str(), nullptr);
    std::optional<Eigen::Vector3d> p = PointIn(detail);
    const std::string body_a = detail.substr(0, detail.find(" <-> "));
    if (!p) {  // where the robot's body was then
      const int bi = BodyIndex(world, body_a);
      const auto frame = std::lower_bound(frames.t.begin(), frames.t.end(), t) - frames.t.begin();
      if (bi >= 0 && frame < static_cast<long>(frames.t.size())) {
        p = frames.X_WB[static_cast<size_t>(frame)][static_cast<size_t>(bi)].translation();
      }
    }
    if (!p) continue;
    const std::string name = "marker: critical contact " + detail.substr(0, detail.find(':')) + " at t = " +
                             Fixed(t, 2) + " s";
    bodies.push_back(MarkerBody(name, {*p}, frames.t, t));
    info.markers.push_back({name, t});
  }
  for (const auto& b : bodies) info.animated += b.t.empty() ? 0 : 1;
  info.bodies = static_cast<int>(bodies.size());

  // FILE.glb staged beside itself and renamed; replay.html the same way.
  const fs::path out_dir = out.has_parent_path() ? out.parent_path() : fs::path(".");
  fs::create_directories(out_dir);
  const fs::path staged = out_dir / ("." + out.stem().string() + ".partial-" + std::to_string(getpid()) + ".glb");
  struct Cleanup {
    fs::path p;
    ~Cleanup() {
      std::error_code e;
      fs::remove(p, e);
    }
  } cleanup{staged};
  twin::WriteAnimatedScene(staged.string(), bodies, "run");
  const std::string glb = ReadText(staged);
  if (glb.size() < 12 || glb.compare(0, 4, "glTF") != 0) {
    throw std::runtime_error("writing '" + req.out + "' failed: the file is not a binary glTF (disk full?)");
  }
  std::string title = summary.value(validation::summary_keys::kScenario, std::string("run"));
  title += " (" + mode + " perception, seed " + std::to_string(seed) + ", " + Fixed(info.duration, 1) + " s)";
  std::string html;
  if (req.html) html = ReplayHtml(glb, title, info.markers, info.duration, SAFECELL_THREE_JS_DIR);
  fs::rename(staged, out);
  info.glb_path = out.string();
  info.glb_bytes = static_cast<long>(glb.size());
  if (req.html) {
    StagedFile page(out_dir, "replay.html");
    page.out() << html;
    page.Commit();
    info.html_path = (out_dir / "replay.html").string();
    info.html_bytes = static_cast<long>(html.size());
  }
  return info;
}

}  // namespace safecell::runner
