// DIR/sweep.html: what a sweep found, for a person: the overview, the
// distributions of the minimum human clearance, the SSM margin and the
// completion delay, their dependence on each varied field, and the failing
// runs worst first with the commands that replay them. Plots by gnuplot
// (gnuplot-nox, as the run's report), embedded; no script but the check
// that every image rendered.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "sweep/sweep.h"
#include "validation/estimate_consistency.h"
#include "validation/gnuplot.h"
#include "validation/html.h"

namespace safecell::sweep {

namespace fs = std::filesystem;
using validation::Esc;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct Metric {
  const char* id;
  const char* label;  // axis label
  double SweepRun::*field;
  double guide;       // a vertical guide (the violation line), NaN: none
};
const Metric kMetrics[] = {
    {"clearance", "minimum human clearance (m)", &SweepRun::min_clearance, 0.0},
    {"ssm", "worst SSM margin D - S_p (m)", &SweepRun::ssm_margin, 0.0},
    {"delay", "completion delay (s)", &SweepRun::completion_delay, kNaN},
};

std::string HtmlNumber(double v, const char* format = "%.3f") {
  if (!std::isfinite(v)) return "&ndash;";
  char b[48];
  std::snprintf(b, sizeof(b), format, v);
  return b;
}

std::string ReadBytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

bool Failing(const SweepRun& r) { return !r.ok || r.verdict != "PASS"; }

// A panel with nothing to draw (gnuplot refuses a plot without a point): it says why.
void EmptyPanel(std::ostringstream& gp, const char* why) {
  gp << "unset arrow\nset label 1 '" << why << "' at graph 0.5, graph 0.5 center\nset xrange [0:1]\nset yrange [0:1]\n"
     << "plot NaN notitle\nunset label 1\nset autoscale\n";
}

// The distributions: one histogram a metric, PASS and FAIL runs stacked.
std::string Histograms(const std::vector<SweepRun>& runs, const fs::path& work, std::vector<std::string>* notes) {
  std::ostringstream gp;
  const fs::path png = work / "distributions.png";
  gp << "set terminal pngcairo size 1500,420 font 'DejaVu Sans,11'\nset output '" << png.string() << "'\n"
     << "set multiplot layout 1,3\nset style fill solid 0.85 border -1\nset grid ytics\nset ylabel 'runs'\n"
     << "set key top left opaque box\n";
  for (const Metric& m : kMetrics) {
    std::vector<double> v_pass, v_fail;
    for (const SweepRun& r : runs) {
      const double v = r.*m.field;
      if (!r.ok || !std::isfinite(v)) continue;
      (r.verdict == "PASS" ? v_pass : v_fail).push_back(v);
    }
    const std::size_t n = v_pass.size() + v_fail.size();
    gp << "set xlabel '" << m.label << "'\n";
    if (n == 0) {
      notes->push_back(std::string(m.label) + ": no run has a known value");
      EmptyPanel(gp, "no known value");
      continue;
    }
    std::vector<double> all = v_pass;
    all.insert(all.end(), v_fail.begin(), v_fail.end());
    const auto [lo_it, hi_it] = std::minmax_element(all.begin(), all.end());
    const double lo = *lo_it, hi = *hi_it;
    const int bins = std::clamp(static_cast<int>(std::sqrt(static_cast<double>(n))), 5, 25);
    const double width = hi > lo ? (hi - lo) / bins : 1.0;
    std::vector<double> centre(static_cast<std::size_t>(bins)), pass(centre.size(), 0.0), total(centre.size(), 0.0);
    for (int b = 0; b < bins; ++b) centre[static_cast<std::size_t>(b)] = lo + (b + 0.5) * width;
    auto bin = [&](double v) {
      return static_cast<std::size_t>(std::clamp(static_cast<int>((v - lo) / width), 0, bins - 1));
    };
    for (double v : v_pass) pass[bin(v)] += 1.0, total[bin(v)] += 1.0;
    for (double v : v_fail) total[bin(v)] += 1.0;
    const fs::path data = work / (std::string(m.id) + "_hist.dat");
    validation::WriteGnuplotData(data, {&centre, &pass, &total});
    gp << "set boxwidth " << width * 0.92 << "\nset xrange [" << lo - width << ":" << hi + width << "]\nset yrange [0:*]\n";
    gp << "unset arrow\n";
    if (std::isfinite(m.guide) && m.guide > lo - width && m.guide < hi + width) {
      gp << "set arrow from " << m.guide << ", graph 0 to " << m.guide << ", graph 1 nohead lw 2 dt 2 lc rgb '#444444'\n";
    }
    gp << "plot '" << data.string() << "' using 1:3 with boxes lc rgb '#d62728' title 'FAIL', '' using 1:2 with boxes lc "
          "rgb '#2ca02c' title 'PASS'\n";
  }
  gp << "unset multiplot\n";
  const fs::path script = work / "distributions.gp";
  std::ofstream(script) << gp.str();
  validation::RunGnuplot("gnuplot", script);
  return ReadBytes(png);
}

// Each metric against each varied field: PASS green, FAIL red.
std::string Dependence(const SweepSpec& spec, const std::vector<SweepRun>& runs, const fs::path& work) {
  const std::size_t rows = spec.vary.size();
  std::ostringstream gp;
  const fs::path png = work / "dependence.png";
  gp << "set terminal pngcairo size 1500," << 330 * rows + 40 << " font 'DejaVu Sans,11'\nset output '" << png.string()
     << "'\nset multiplot layout " << rows << ",3\nset grid\nset key top left opaque box\n";
  for (std::size_t j = 0; j < rows; ++j) {
    for (const Metric& m : kMetrics) {
      std::vector<double> x, y_pass, y_fail;
      for (const SweepRun& r : runs) {
        if (!r.ok) continue;
        x.push_back(std::strtod(r.values[j].c_str(), nullptr));
        const double v = r.*m.field;
        y_pass.push_back(r.verdict == "PASS" ? v : kNaN);
        y_fail.push_back(r.verdict == "PASS" ? kNaN : v);
      }
      gp << "set xlabel " << validation::GnuplotQuote(spec.vary[j].path) << " noenhanced\nset ylabel '" << m.label << "'\n";
      const bool any = std::any_of(y_pass.begin(), y_pass.end(), [](double v) { return std::isfinite(v); }) ||
                       std::any_of(y_fail.begin(), y_fail.end(), [](double v) { return std::isfinite(v); });
      if (!any) {
        EmptyPanel(gp, "no run has a known value");
        continue;
      }
      gp << "set autoscale y\n";
      const fs::path data = work / (std::string(m.id) + "_vs_" + std::to_string(j) + ".dat");
      validation::WriteGnuplotData(data, {&x, &y_pass, &y_fail});
      gp << "set xrange [" << spec.vary[j].lo << ":" << spec.vary[j].hi << "]\n";
      if (spec.vary[j].lo == spec.vary[j].hi) gp << "set xrange [" << spec.vary[j].lo - 1 << ":" << spec.vary[j].hi + 1 << "]\n";
      gp << "unset arrow\n";
      if (std::isfinite(m.guide)) gp << "set arrow from graph 0, first " << m.guide << " to graph 1, first " << m.guide
                                     << " nohead lw 2 dt 2 lc rgb '#444444'\n";
      gp << "plot '" << data.string() << "' using 1:2 with points pt 7 ps 0.8 lc rgb '#2ca02c' title 'PASS', '' using 1:3 "
            "with points pt 7 ps 0.8 lc rgb '#d62728' title 'FAIL'\n";
    }
  }
  gp << "unset multiplot\n";
  const fs::path script = work / "dependence.gp";
  std::ofstream(script) << gp.str();
  validation::RunGnuplot("gnuplot", script);
  return ReadBytes(png);
}

void Image(std::ostringstream& h, const std::string& png, const std::string& alt) {
  if (!validation::IsPng(png)) {
    h << "<p class=\"nr\">Not drawn: " << Esc(alt) << " (gnuplot wrote no image).</p>\n";
    return;
  }
  h << "<img alt=\"" << Esc(alt) << "\" src=\"data:image/png;base64," << validation::Base64(png) << "\">\n";
}

constexpr const char* kStyle = R"(
body { font-family: 'DejaVu Sans', Arial, sans-serif; margin: 1.5em auto; max-width: 1540px; color: #111111; }
h1 { font-size: 1.6em; margin-bottom: 0.2em; } h2 { margin-top: 1.4em; border-bottom: 1px solid #cccccc; }
table { border-collapse: collapse; margin: 0.6em 0; font-size: 0.92em; }
th, td { border: 1px solid #cccccc; padding: 0.25em 0.6em; text-align: left; vertical-align: top; }
th { background: #f2f2f2; } td.num { text-align: right; font-variant-numeric: tabular-nums; }
.pass { color: #1a7f37; font-weight: bold; } .fail { color: #c62828; font-weight: bold; }
code { font-size: 0.85em; word-break: break-all; } img { max-width: 100%; border: 1px solid #dddddd; }
.nr { color: #8a6d00; } .caption { font-size: 0.92em; color: #333333; }
footer { margin-top: 2em; font-size: 0.85em; color: #555555; border-top: 1px solid #cccccc; padding-top: 0.5em; }
)";

}  // namespace

void WriteSweepHtml(const SweepSpec& spec, const std::vector<SweepRun>& runs, const std::string& path) {
  const validation::TempFolder work(false, "sweep");
  std::vector<std::string> notes;
  const std::string hist = Histograms(runs, work.path(), &notes);
  const std::string dep = spec.vary.empty() ? std::string() : Dependence(spec, runs, work.path());

  int ok = 0, pass = 0, violated = 0, standing = 0, furniture = 0, unknown = 0, completed = 0;
  const SweepRun* worst = nullptr;
  std::vector<double> delays, efficiencies;
  double rmse_sum = 0.0;
  int rmse_n = 0;
  long tracked = 0, over = 0, uncovered = 0;  // the watchers' ticks over Z_d, summed over the runs
  long tracked_script = 0, over_script = 0, script_unknown = 0;  // ... within her script's time
  std::vector<validation::RunNees> nees_moving;  // the watchers' NEES per run over its moving ticks
  int nees_unknown = 0;  // runs with the watchers whose summary has no NEES figures (an older version's)
  for (const SweepRun& r : runs) {
    if (!r.ok) continue;
    ++ok;
    pass += r.verdict == "PASS";
    violated += r.ssm_violations > 0 || r.critical_contacts > 0;
    standing += r.standing_contacts > 0;
    furniture += r.furniture_contacts > 0;
    unknown += r.unknown_clearance_ticks > 0;
    completed += r.completed;
    if (std::isfinite(r.completion_delay)) delays.push_back(r.completion_delay);
    if (std::isfinite(r.efficiency)) efficiencies.push_back(r.efficiency);
    if (std::isfinite(r.perception_rmse)) rmse_sum += r.perception_rmse, ++rmse_n;
    if (r.tracked_ticks >= 0 && r.over_z_d >= 0 && r.over_z_d_uncovered >= 0) {
      tracked += r.tracked_ticks;
      over += r.over_z_d;
      uncovered += r.over_z_d_uncovered;
      if (r.tracked_ticks_on_script >= 0 && r.over_z_d_on_script >= 0) {
        tracked_script += r.tracked_ticks_on_script;
        over_script += r.over_z_d_on_script;
      } else {
        ++script_unknown;
      }
    }
    if (r.nees_moving_samples > 0) nees_moving.push_back({r.nees_moving_samples, r.nees_moving_mean, r.nees_moving_n_eff});
    if (r.tracked_ticks > 0 && r.nees_samples < 0) ++nees_unknown;
    if (std::isfinite(r.min_clearance) && (!worst || r.min_clearance < worst->min_clearance)) worst = &r;
  }
  std::sort(delays.begin(), delays.end());
  std::sort(efficiencies.begin(), efficiencies.end());

  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>safecell sweep: "
    << Esc(spec.scenario) << "</title>\n<style>" << kStyle << "</style>\n</head>\n<body>\n";
  h << "<h1>Sweep of " << Esc(spec.scenario) << ": " << runs.size() << " runs</h1>\n";
  h << "<p>Design: " << Esc(spec.design == "lhs" ? "Latin hypercube" : "uniform") << ", sampling seed " << spec.seed
    << (spec.perception ? ", perception " + Esc(*spec.perception) : std::string()) << ".</p>\n<table>\n<tr><th>varied field</th><th>from</th><th>to</th></tr>\n";
  for (const VariedField& v : spec.vary) {
    h << "<tr><td><code>" << Esc(v.path) << "</code></td><td class=\"num\">" << v.lo << "</td><td class=\"num\">" << v.hi
      << "</td></tr>\n";
  }
  h << "</table>\n";
  if (!spec.sets.empty()) {
    h << "<p>Fields set for every run:";
    for (const std::string& s : spec.sets) h << " <code>" << Esc(s) << "</code>";
    h << "</p>\n";
  }

  h << "<h2>Overview</h2>\n<table>\n";
  auto row = [&](const std::string& k, const std::string& v) { h << "<tr><th>" << k << "</th><td>" << v << "</td></tr>\n"; };
  row("runs finished", std::to_string(ok) + " of " + std::to_string(runs.size()) +
                           (ok < static_cast<int>(runs.size()) ? " (<span class=\"fail\">" +
                                                                     std::to_string(runs.size() - ok) + " failed</span>)"
                                                               : std::string()));
  row("verdict", "<span class=\"pass\">PASS " + std::to_string(pass) + "</span>, <span class=\"fail\">FAIL " +
                     std::to_string(ok - pass) + "</span>");
  row("runs with an SSM violation or a critical contact (a moving robot touches her)",
      std::to_string(violated) + " of " + std::to_string(ok) + " (" + HtmlNumber(ok ? 100.0 * violated / ok : kNaN, "%.1f") + " %)");
  row("runs with a standing contact (she walked into a robot at standstill; reported, not a failure)",
      std::to_string(standing) + " of " + std::to_string(ok));
  row("runs with a robot or the carried load against the furniture beyond the plan",
      std::to_string(furniture) + " of " + std::to_string(ok));
  row("runs with a tick whose clearance neither FCL nor Bullet could answer", std::to_string(unknown) + " of " +
                                                                                 std::to_string(ok));
  if (tracked > 0) {
    row("the watchers' error over Z_d (tracked ticks of every run)",
        std::to_string(over) + " of " + std::to_string(tracked) + " (" + HtmlNumber(static_cast<double>(over) / tracked, "%.1e") +
            "); with the true SSM margin below the error: " + std::to_string(uncovered));
    // What a calibration budgets (1e-4): the ticks within her script's time,
    // a random walk's stand at its exit after it left out (safecell calibrate).
    if (tracked_script > 0) {
      row("... within her script's time (a random walk's: until she reaches its exit; a calibrated Z_d budgets 1e-4)",
          std::to_string(over_script) + " of " + std::to_string(tracked_script) + " (" +
              HtmlNumber(static_cast<double>(over_script) / tracked_script, "%.1e") + ")" +
              (script_unknown > 0 ? "; " + std::to_string(script_unknown) + " runs of an older version left out" : std::string()));
    }
  }
  // Over the moving ticks only: the runs' walks differ, their stops may
  // not (a fixed exit is one spot in every run, one draw for the sweep), so
  // a pooled band over every tick would count a shared spot once a run.
  if (const validation::PooledNees pn = validation::PoolNees(nees_moving); pn.runs > 0) {
    row("the estimate's plan NEES while she moves, pooled over the runs (2 when consistent)",
        HtmlNumber(pn.nees_mean, "%.2f") + " over " + std::to_string(pn.runs) + " runs, 95 % band " +
            HtmlNumber(pn.band_lo, "%.2f") + "-" + HtmlNumber(pn.band_hi, "%.2f") + " at " +
            HtmlNumber(pn.n_eff, "%.0f") + " effective samples: " +
            (pn.inside_band() ? std::string("inside")
             : pn.nees_mean < pn.band_lo ? std::string("<strong>below</strong> (the covariance too wide)")
                                         : std::string("<strong>above</strong> (the covariance too small)")) +
            (nees_unknown > 0 ? "; " + std::to_string(nees_unknown) +
                                    " runs without the figures (summaries of an older version) left out"
                              : std::string()));
  }
  if (worst) {
    row("worst minimum human clearance", HtmlNumber(worst->min_clearance) + " m, run " + std::to_string(worst->index) +
                                             ": <code>" + Esc(worst->command) + "</code>");
  } else {
    row("worst minimum human clearance", "not known in any run");
  }
  row("task completed", std::to_string(completed) + " of " + std::to_string(ok));
  if (!delays.empty()) {
    row("completion delay (completed runs)", "median " + HtmlNumber(delays[delays.size() / 2], "%.1f") + " s, max " +
                                                 HtmlNumber(delays.back(), "%.1f") + " s");
  }
  if (!efficiencies.empty()) {
    double sum = 0.0;
    for (double e : efficiencies) sum += e;
    row("efficiency, nominal task time / completion time (completed runs)",
        "mean " + HtmlNumber(sum / efficiencies.size()) + ", median " +
            HtmlNumber(efficiencies[efficiencies.size() / 2]) + ", least " + HtmlNumber(efficiencies.front()));
  }
  if (rmse_n > 0) row("perception position RMSE (mean over runs)", HtmlNumber(rmse_sum / rmse_n) + " m");
  h << "</table>\n";

  h << "<h2>Distributions</h2>\n<p class=\"caption\">Runs by their minimum human clearance (link-level, FCL), their "
       "worst ISO/TS 15066 separation margin (below the dashed 0 line: a violation) and their completion delay beyond "
       "the nominal task (completed runs only); green PASS, red FAIL, stacked.</p>\n";
  Image(h, hist, "distributions of clearance, SSM margin and completion delay");
  for (const std::string& n : notes) h << "<p class=\"nr\">" << Esc(n) << "</p>\n";
  if (!dep.empty()) {
    h << "<h2>Dependence on each varied field</h2>\n<p class=\"caption\">One row a varied field, one point a run.</p>\n";
    Image(h, dep, "each figure against each varied field");
  }

  std::vector<const SweepRun*> failing;
  for (const SweepRun& r : runs) {
    if (r.ok && Failing(r)) failing.push_back(&r);
  }
  // Worst (smallest) clearance first; runs whose clearance is unknown last.
  std::sort(failing.begin(), failing.end(), [](const SweepRun* a, const SweepRun* b) {
    const bool ka = std::isfinite(a->min_clearance), kb = std::isfinite(b->min_clearance);
    if (ka != kb) return ka;
    if (ka && a->min_clearance != b->min_clearance) return a->min_clearance < b->min_clearance;
    return a->index < b->index;
  });
  h << "<h2>Failing runs, worst first</h2>\n";
  if (failing.empty()) {
    h << "<p>No run has a FAIL verdict.</p>\n";
  } else {
    h << "<table>\n<tr><th>run</th>";
    for (const VariedField& v : spec.vary) h << "<th><code>" << Esc(v.path) << "</code></th>";
    h << "<th>min clearance (m)</th><th>SSM margin (m)</th><th>SSM violations</th><th>critical / standing contacts</th><th>completed</th>"
         "<th>failed criteria</th><th>replay</th></tr>\n";
    for (const SweepRun* r : failing) {
      h << "<tr><td class=\"num\">" << r->index << "</td>";
      for (const std::string& v : r->values) h << "<td class=\"num\">" << Esc(v) << "</td>";
      h << "<td class=\"num\">" << HtmlNumber(r->min_clearance) << "</td><td class=\"num\">" << HtmlNumber(r->ssm_margin)
        << "</td><td class=\"num\">" << r->ssm_violations << "</td><td class=\"num\">" << r->critical_contacts << " / "
        << r->standing_contacts
        << "</td><td>" << (r->completed ? "yes" : "no") << "</td><td>" << Esc(r->failed_criteria) << "</td><td><code>"
        << Esc(r->command) << "</code></td></tr>\n";
    }
    h << "</table>\n";
  }
  std::vector<const SweepRun*> errors;
  for (const SweepRun& r : runs) {
    if (!r.ok) errors.push_back(&r);
  }
  if (!errors.empty()) {
    h << "<h2>Runs that did not finish</h2>\n<table>\n<tr><th>run</th><th>error</th><th>replay</th></tr>\n";
    for (const SweepRun* r : errors) {
      h << "<tr><td class=\"num\">" << r->index << "</td><td>" << Esc(r->error) << "</td><td><code>" << Esc(r->command)
        << "</code></td></tr>\n";
    }
    h << "</table>\n";
  }
  h << "<footer>\n<p>Written by safecell sweep into " << Esc(fs::absolute(spec.out_dir).lexically_normal().string())
    << " (sweep.csv: one row a run). Plots: gnuplot. Every image is embedded in this file.</p>\n"
    << "<p id=\"image-check\" data-images=\"?\" data-broken=\"?\">Images: not checked (scripts disabled).</p>\n"
    << "</footer>\n" << validation::ImageCheckScript() << "</body>\n</html>\n";

  const std::string part = path + ".part";
  {
    std::ofstream out(part, std::ios::binary);
    out << h.str();
    if (!out.flush()) throw std::runtime_error("cannot write '" + part + "' (disk full?)");
  }
  std::error_code ec;
  fs::rename(part, path, ec);
  if (ec) throw std::runtime_error("cannot rename '" + part + "': " + ec.message());
}

}  // namespace safecell::sweep
