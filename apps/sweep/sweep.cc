// The sweep: sampling, one run, the folder (the rows: sweep_rows.cc; the drivers: sweep_driver.cc, sweep_mpi.cc).
#include "sweep/sweep.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "runner/run.h"
#include "scenario/scenario.h"
#include "validation/sha256.h"

namespace safecell::sweep {

namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// SplitMix64: well-mixed 64-bit values from (seed, stream, index), the same
// on every platform (std::uniform_real_distribution is not).
std::uint64_t Mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}
std::uint64_t Hash(std::uint64_t seed, std::uint64_t a, std::uint64_t b) { return Mix(Mix(Mix(seed) ^ a) ^ b); }
double Unit(std::uint64_t bits) { return static_cast<double>(bits >> 11) * 0x1.0p-53; }  // [0, 1)

bool IsInteger(const std::string& s) {
  std::size_t i = (!s.empty() && (s[0] == '-' || s[0] == '+')) ? 1 : 0;
  return i < s.size() && s.find_first_not_of("0123456789", i) == std::string::npos;
}

bool ParseNumber(const std::string& s, double* out) {
  char* end = nullptr;
  *out = std::strtod(s.c_str(), &end);
  return !s.empty() && end && *end == '\0' && std::isfinite(*out);
}

std::string Format(double v, bool integer) {
  char b[40];
  if (integer) {
    std::snprintf(b, sizeof(b), "%lld", static_cast<long long>(std::llround(v)));
  } else {
    std::snprintf(b, sizeof(b), "%.6g", v);
  }
  return b;
}

// A word for a shell command line: quoted when it holds anything special.
std::string ShellWord(const std::string& w) {
  if (!w.empty() && w.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-+=.,/:[]@%") ==
                        std::string::npos) {
    return w;
  }
  std::string q = "'";
  for (char c : w) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

bool MentionsSeed(const SweepSpec& spec) {
  for (const std::string& s : spec.sets) {
    if (s.rfind("seed=", 0) == 0) return true;
  }
  for (const VariedField& v : spec.vary) {
    if (v.path == "seed") return true;
  }
  return false;
}

std::string RunDir(const SweepSpec& spec, int index) {
  const int width = std::max<int>(4, static_cast<int>(std::to_string(std::max(spec.runs - 1, 0)).size()));
  char b[32];
  std::snprintf(b, sizeof(b), "%0*d", width, index);
  return (fs::path(spec.out_dir) / "runs" / b).string();
}

// Every field a run sets, in order: the sweep's --set, its options as
// fields (so the recorded scenario and its hash say all of it), the
// sampled values, the run's seed.
std::vector<std::string> RunSets(const SweepSpec& spec, const SweepRun& run) {
  std::vector<std::string> sets = spec.sets;
  if (spec.duration) sets.push_back("duration=" + Format(*spec.duration, false));
  if (spec.perception) sets.push_back("perception.mode=" + *spec.perception);
  for (std::size_t j = 0; j < spec.vary.size(); ++j) sets.push_back(spec.vary[j].path + "=" + run.values[j]);
  if (!MentionsSeed(spec)) sets.push_back("seed=" + std::to_string(run.seed));
  return sets;
}

std::vector<scenario::FieldOverride> Overrides(const std::vector<std::string>& sets) {
  std::vector<scenario::FieldOverride> out;
  for (const std::string& s : sets) out.push_back(scenario::ParseOverride(s));
  return out;
}

nlohmann::json Definition(const SweepSpec& spec) {
  nlohmann::json vary = nlohmann::json::array();
  for (const VariedField& v : spec.vary) {
    vary.push_back({{"path", v.path}, {"lo", v.lo}, {"hi", v.hi}, {"integer", v.integer}});
  }
  nlohmann::json def = {{"scenario", spec.scenario},
          {"sets", spec.sets},
          {"vary", vary},
          {"seed", spec.seed},
          {"design", spec.design},
          {"perception", spec.perception ? nlohmann::json(*spec.perception) : nlohmann::json()},
          {"duration", spec.duration ? nlohmann::json(*spec.duration) : nlohmann::json()}};
  if (spec.error_ratios) def["error_ratios"] = true;  // absent otherwise: earlier sweeps' folders still resume
  return def;
}

std::optional<nlohmann::json> ReadJson(const fs::path& p) {
  std::ifstream in(p);
  if (!in) return std::nullopt;
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception&) {
    return std::nullopt;
  }
}

}  // namespace

std::string FormatValue(const VariedField& field, double v) { return Format(v, field.integer); }

VariedField ParseVary(const std::string& text) {
  const std::size_t eq = text.find('=');
  const std::size_t colon = text.find(':', eq == std::string::npos ? 0 : eq);
  if (eq == std::string::npos || eq == 0 || colon == std::string::npos) {
    throw SweepError("--vary '" + text + "': write PATH=LO:HI, e.g. --vary operator.script[5].speed=0.8:2.0");
  }
  VariedField v;
  v.path = text.substr(0, eq);
  const std::string lo = text.substr(eq + 1, colon - eq - 1), hi = text.substr(colon + 1);
  if (!ParseNumber(lo, &v.lo) || !ParseNumber(hi, &v.hi)) {
    throw SweepError("--vary '" + text + "': LO and HI must be finite numbers");
  }
  if (!(v.lo <= v.hi)) throw SweepError("--vary '" + text + "': LO must not exceed HI");
  v.integer = IsInteger(lo) && IsInteger(hi);
  return v;
}

void CheckSweepLoads(const SweepSpec& spec) {
  std::vector<scenario::FieldOverride> probe;
  for (const std::string& s : spec.sets) probe.push_back(scenario::ParseOverride(s));
  for (const auto& v : spec.vary) probe.push_back({v.path, FormatValue(v, v.lo)});
  scenario::LoadScenario(spec.scenario, probe);
}

std::vector<SweepRun> PlanSweep(const SweepSpec& spec) {
  const int k = spec.runs;
  std::vector<SweepRun> runs(static_cast<std::size_t>(k));
  // Latin hypercube: per field, one run in each of K equal strata, the
  // strata shuffled (Fisher-Yates on the field's own stream).
  std::vector<std::vector<int>> strata(spec.vary.size());
  if (spec.design == "lhs") {
    for (std::size_t j = 0; j < spec.vary.size(); ++j) {
      strata[j].resize(static_cast<std::size_t>(k));
      for (int i = 0; i < k; ++i) strata[j][static_cast<std::size_t>(i)] = i;
      for (int i = k - 1; i > 0; --i) {
        const int r = static_cast<int>(Unit(Hash(spec.seed, 1000 + j, static_cast<std::uint64_t>(i))) * (i + 1));
        std::swap(strata[j][static_cast<std::size_t>(i)], strata[j][static_cast<std::size_t>(r)]);
      }
    }
  }
  for (int i = 0; i < k; ++i) {
    SweepRun& r = runs[static_cast<std::size_t>(i)];
    r.index = i;
    r.seed = Hash(spec.seed, 0, static_cast<std::uint64_t>(i)) >> 33;  // a 31-bit run seed, easy to type
    for (std::size_t j = 0; j < spec.vary.size(); ++j) {
      const VariedField& v = spec.vary[j];
      double u = Unit(Hash(spec.seed, 1 + j, static_cast<std::uint64_t>(i)));
      if (spec.design == "lhs") u = (strata[j][static_cast<std::size_t>(i)] + u) / k;
      double x = v.integer ? std::floor(v.lo + u * (v.hi - v.lo + 1.0)) : v.lo + u * (v.hi - v.lo);
      x = std::min(std::max(x, v.lo), v.hi);
      r.values.push_back(FormatValue(v, x));
    }
    std::string cmd = "safecell run " + ShellWord(spec.scenario) + " --out " + ShellWord(RunDir(spec, i));
    for (const std::string& s : RunSets(spec, r)) cmd += " --set " + ShellWord(s);
    r.command = cmd;
  }
  return runs;
}

void PrepareSweepFolder(const SweepSpec& spec) {
  const fs::path dir(spec.out_dir);
  std::error_code ec;
  const nlohmann::json def = Definition(spec);
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) throw SweepError("--out '" + spec.out_dir + "' exists and is not a folder");
    const auto old = ReadJson(dir / "sweep.json");
    if (old) {
      if (*old != def) {
        std::string what;
        for (const auto& [key, value] : def.items()) {
          if (!old->contains(key) || (*old)[key] != value) what += (what.empty() ? "" : ", ") + key;
        }
        throw SweepError("--out '" + spec.out_dir + "' holds another sweep (its sweep.json differs in: " + what +
                         "); give a new --out, or the same command to resume it");
      }
    } else if (!fs::is_empty(dir, ec)) {
      throw SweepError("--out '" + spec.out_dir + "' exists, is not empty and is not a sweep's folder (no sweep.json): "
                       "give a new or empty folder");
    }
  }
  fs::create_directories(dir / "runs", ec);
  if (ec) throw SweepError("cannot create '" + (dir / "runs").string() + "': " + ec.message());
  const fs::path part = dir / "sweep.json.part";
  {
    std::ofstream out(part);
    out << def.dump(2) << '\n';
    if (!out.flush()) throw std::runtime_error("cannot write '" + part.string() + "'");
  }
  fs::rename(part, dir / "sweep.json", ec);
  if (ec) throw std::runtime_error("cannot rename '" + part.string() + "': " + ec.message());
}

void ExecuteRun(const SweepSpec& spec, SweepRun* run) {
  const fs::path dir = RunDir(spec, run->index);
  try {
    const scenario::ScenarioConfig config = scenario::LoadScenario(spec.scenario, Overrides(RunSets(spec, *run)));
    const auto done = ReadJson(dir / "summary.json");
    const bool complete = done && done->contains("scenario_sha256") && (*done)["scenario_sha256"].is_string() &&
                          (*done)["scenario_sha256"].get<std::string>() == validation::Sha256Hex(config.resolved_text) &&
                          (!spec.error_ratios || fs::exists(dir / "error_over_sigma.json"));
    if (complete) {
      run->resumed = true;
    } else {
      runner::RunOptions opt;
      opt.out_dir = dir.string();
      opt.parallel_cameras = false;  // the sweep's parallelism is its runs
      opt.error_ratios = spec.error_ratios;
      runner::RunScenario(config, opt);
    }
    if (!spec.keep_series) {
      std::error_code ec;
      fs::remove(dir / "timeseries.csv", ec);
    }
    const auto summary = ReadJson(dir / "summary.json");
    if (!summary) throw std::runtime_error("the run left no readable summary.json in " + dir.string());
    ReadRunFigures(*summary, run);
    run->ok = true;
  } catch (const std::exception& e) {
    run->ok = false;
    std::string what = e.what();
    for (char& c : what) {
      if (c == '\n') c = ' ';
    }
    run->error = what;
  }
}

}  // namespace safecell::sweep
