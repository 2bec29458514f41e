// The report's figures through gnuplot, one function a figure (the paper's
// Figs. 6-10, clearance, SSM, positions, top view). Over 450 lines for a
// reason: ten figures sharing one style, one data writer and one gap
// convention; one file keeps them consistent.

#include "validation/report_figures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <limits>
#include <sstream>

#include "validation/gnuplot.h"

namespace safecell::validation {

namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
const char* const kColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#ff7f0e", "#9467bd", "#8c564b", "#e377c2", "#17becf"};
// Each phase of the safety layer on the timeline: its state name and fill.
struct PhaseStyle {
  const char* state;
  const char* fill;
};
constexpr PhaseStyle kPhaseStyles[] = {
    {"scaling", "#dbe8ff"}, {"impedance", "#ffdcdc"}, {"avoidance", "#ffdcdc"},
    {"failsafe", "#ffd08a"}, {"standstill", "#d6d6d6"}};
int PhaseStyleOf(const std::string& state) {
  for (size_t k = 0; k < std::size(kPhaseStyles); ++k) {
    if (state == kPhaseStyles[k].state) return static_cast<int>(k);
  }
  return 0;
}

std::string Num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%.6g", v);
  return buf;
}

bool AnyFinite(const std::vector<double>& v) {
  return std::any_of(v.begin(), v.end(), [](double x) { return std::isfinite(x); });
}

std::string ReadText(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// One line of a panel: its values on the timeseries' t, NaN where unknown.
struct Line {
  std::string title;
  std::vector<double> y;
  std::string style;   // after "with lines": width, colour, dash
  bool fill_negative = false;  // also fill the part below 0 (the SSM margin's violations)
  bool reference = false;      // a constant guide (the 0 line): kept in range, not data
};

struct Panel {
  std::string ylabel;
  std::vector<Line> lines;
  bool log_y = false;
  std::optional<double> y_lo, y_hi;  // fixed ends of the y range (else the data's)
};

// A step of 1, 2 or 5 x 10^k giving about `ticks` intervals over `span`.
double NiceStep(double span, int ticks) {
  const double raw = span / ticks;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (const double m : {1.0, 2.0, 5.0}) {
    if (m * p >= raw) return m * p;
  }
  return 10.0 * p;
}

// The panel's y range and tics: about 5 tics over the data (and the fixed
// ends), so that short panels stay readable. A few extreme values (beyond
// 4x the span of the central 98 %) would flatten everything else: the range
// then covers the central values, and `clipped` says what lies outside
// (the lines run off the panel's edge there).
std::string YAxis(const Panel& p, const std::vector<double>& t, std::string* clipped) {
  if (p.log_y) return "set logscale y\nset format y '%.0e'\nset autoscale y\nset ytics autofreq\n";
  std::vector<double> values;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo, t_lo = 0.0, t_hi = 0.0;
  double ref_lo = lo, ref_hi = -lo;  // reference lines (the 0 line) stay in range
  // The extremes, set only when the range is to leave them out.
  double data_lo = std::numeric_limits<double>::infinity(), data_hi = -data_lo;
  for (const auto& l : p.lines) {
    for (size_t i = 0; i < l.y.size(); ++i) {
      const double v = l.y[i];
      if (!std::isfinite(v)) continue;
      if (l.reference) {
        ref_lo = std::min(ref_lo, v), ref_hi = std::max(ref_hi, v);
        continue;
      }
      values.push_back(v);
      if (v < lo) lo = v, t_lo = i < t.size() ? t[i] : 0.0;
      if (v > hi) hi = v, t_hi = i < t.size() ? t[i] : 0.0;
    }
  }
  if (values.size() >= 20) {
    std::sort(values.begin(), values.end());
    const double q1 = values[values.size() / 100], q99 = values[values.size() - 1 - values.size() / 100];
    const double central = q99 - q1;
    if (central > 0.0 && hi - lo > 4.0 * central) {
      // Keep every value within one central span of the central 98 %.
      double in_lo = q99, in_hi = q1;
      for (const double v : values) {
        if (v >= q1 - central && v <= q99 + central) in_lo = std::min(in_lo, v), in_hi = std::max(in_hi, v);
      }
      // Values off the chart across 0 from the rest: show the axis cross 0,
      // so that the line visibly leaves on that side.
      const double span = in_hi - in_lo;
      if (lo < 0.0 && in_lo >= 0.0) in_lo = -0.15 * span;
      if (hi > 0.0 && in_hi <= 0.0) in_hi = 0.15 * span;
      data_lo = lo, data_hi = hi;
      lo = in_lo, hi = in_hi;
    }
  }
  lo = std::min(lo, ref_lo), hi = std::max(hi, ref_hi);
  if (p.y_lo) lo = *p.y_lo;
  if (p.y_hi) hi = *p.y_hi;
  if (!(hi > lo)) {
    const double pad = std::max(1e-9, 0.1 * std::abs(lo));
    lo -= pad, hi += pad;
  }
  const double step = NiceStep(hi - lo, 5);
  const double a = p.y_lo ? lo : step * std::floor(lo / step), b = p.y_hi ? hi : step * std::ceil(hi / step);
  std::string note;
  if (data_lo < a) note += "min " + Num(data_lo) + " at t = " + Num(t_lo) + " s";
  if (data_hi > b) note += std::string(note.empty() ? "" : ", ") + "max " + Num(data_hi) + " at t = " + Num(t_hi) + " s";
  if (!note.empty()) *clipped = "off the chart: " + note;
  return "set yrange [" + Num(a) + ":" + Num(b) + "]\nset ytics " + Num(step) + "\nset format y '%g'\n";
}

// A figure over time: panels stacked, sharing t and the shaded phases.
struct TimeFigure {
  ReportFigure meta;
  std::vector<Panel> panels;
  int panel_height = 300;   // px
  std::vector<std::pair<double, std::string>> markers;  // dashed vertical lines: t, label
};

// What the run records over time, column by column; what it lacks is noted
// in the figure that asked for it.
class Timeseries {
 public:
  explicit Timeseries(const RunFolder& run) : run_(run) {
    t_ = run.timeseries.Numbers("t");
    valid_ = run.timeseries.Numbers("operator_valid");
  }
  const std::vector<double>& t() const { return t_; }
  bool usable() const { return AnyFinite(t_); }

  // The column, or empty (noted in `fig`) when absent or never known.
  std::vector<double> Column(const std::string& name, ReportFigure* fig) const {
    if (!run_.timeseries.Has(name)) {
      fig->not_recorded.push_back(name + " (no such column in timeseries.csv)");
      return {};
    }
    std::vector<double> v = run_.timeseries.Numbers(name);
    if (!AnyFinite(v)) {
      fig->not_recorded.push_back(name + " (every value unknown)");
      return {};
    }
    return v;
  }
  // The same, unknown (NaN) where the leader had no valid operator estimate
  // (operator_valid = 0): the controller's f, d and their derivatives are
  // placeholders there.
  std::vector<double> BeliefColumn(const std::string& name, ReportFigure* fig) const {
    std::vector<double> v = Column(name, fig);
    if (v.empty() || valid_.empty()) return v;
    for (size_t i = 0; i < v.size(); ++i) {
      if (valid_[i] == 0.0) v[i] = kNaN;
    }
    return v;
  }
  bool has_validity() const { return AnyFinite(valid_); }

 private:
  const RunFolder& run_;
  std::vector<double> t_, valid_;
};

// Scaling and impedance phases: summary.json's list, else the state column.
std::vector<PhaseRecord> Phases(const RunFolder& run, const std::vector<double>& t) {
  if (run.summary.phases) return *run.summary.phases;
  std::vector<PhaseRecord> out;
  const auto state = run.timeseries.Texts("state");
  for (size_t i = 0; i < state.size() && i < t.size(); ++i) {
    const std::string& s = state[i];
    const bool active = s != "nominal" && !s.empty();
    if (!out.empty() && out.back().t_end < 0.0) {
      if (s != out.back().state) out.back().t_end = t[i];
    }
    if (active && (out.empty() || out.back().t_end >= 0.0)) out.push_back({s, t[i], -1.0});
  }
  if (!out.empty() && out.back().t_end < 0.0) out.back().t_end = t.empty() ? 0.0 : t.back();
  return out;
}

void AddLine(Panel* p, const std::string& title, std::vector<double> y, const std::string& style) {
  if (!y.empty()) p->lines.push_back({title, std::move(y), style, false, false});
}

std::string Style(int color, double width = 1.5, int dash = 1) {
  return "lw " + Num(width) + " lc rgb '" + kColors[color % 8] + "'" + (dash > 1 ? " dt " + std::to_string(dash) : "");
}

std::string Terminal(int width, int height, const fs::path& png) {
  return "set terminal pngcairo size " + std::to_string(width) + "," + std::to_string(height) +
         " font 'DejaVu Sans,10' noenhanced\n" + "set output " + GnuplotQuote(png.string()) + "\n" +
         "set encoding utf8\nset grid xtics ytics back lt 1 lw 1 lc rgb '#d8d8d8'\nset border lc rgb '#444444'\n"
         "set style textbox opaque noborder\n";
}

void Draw(const std::string& gnuplot, const fs::path& work_dir, const std::string& id, const std::string& script,
          ReportFigure* fig) {
  const fs::path script_path = work_dir / (id + ".gp");
  std::ofstream(script_path) << script;
  RunGnuplot(gnuplot, script_path);
  const fs::path png = work_dir / (id + ".png");
  if (!fs::exists(png)) throw GnuplotError("gnuplot wrote no " + png.string() + " from " + script_path.string());
  fig->png = ReadText(png);
}

void DrawTimeFigure(TimeFigure* f, const std::vector<double>& t, const std::vector<PhaseRecord>& phases,
                    const std::string& gnuplot, const fs::path& work_dir) {
  f->panels.erase(std::remove_if(f->panels.begin(), f->panels.end(), [](const Panel& p) { return p.lines.empty(); }),
                  f->panels.end());
  if (f->panels.empty()) return;
  if (!AnyFinite(t)) {
    f->meta.not_recorded.push_back("t (timeseries.csv has no time column or no row)");
    return;
  }

  // One data file: t, then every line of every panel.
  std::vector<const std::vector<double>*> columns = {&t};
  for (const auto& p : f->panels) {
    for (const auto& l : p.lines) columns.push_back(&l.y);
  }
  const fs::path data = work_dir / (f->meta.id + ".dat");
  WriteGnuplotData(data, columns);

  double t0 = std::numeric_limits<double>::infinity(), t1 = -t0;
  for (double v : t) {
    if (std::isfinite(v)) t0 = std::min(t0, v), t1 = std::max(t1, v);
  }
  if (!(t1 > t0)) t1 = t0 + 1.0;

  const int n = static_cast<int>(f->panels.size());
  std::ostringstream s;
  s << Terminal(1000, 60 + f->panel_height * n, work_dir / (f->meta.id + ".png"));
  s << "set key outside top center horizontal samplen 2.5 spacing 1.1 width 1\n";
  s << "set lmargin 12\nset rmargin 4\n";
  s << "set xrange [" << Num(t0) << ":" << Num(t1) << "]\n";
  bool has_phase[std::size(kPhaseStyles)] = {};
  int obj = 1;
  for (const auto& ph : phases) {
    const int style = PhaseStyleOf(ph.state);
    has_phase[style] = true;
    s << "set object " << obj++ << " rect from " << Num(ph.t_start) << ", graph 0 to " << Num(ph.t_end)
      << ", graph 1 behind fc rgb '" << kPhaseStyles[style].fill << "' fs solid 1.0 noborder\n";
  }
  int marker = 1;
  for (const auto& [tm, label] : f->markers) {
    s << "set arrow " << marker << " from " << Num(tm) << ", graph 0 to " << Num(tm)
      << ", graph 1 nohead dt 2 lw 1.2 lc rgb '#333333' front\n";
    s << "set label " << marker++ << " " << GnuplotQuote(label) << " at " << Num(tm)
      << ", graph 0.96 left offset 0.6,0 front tc rgb '#333333' font ',9'\n";
  }
  s << "set multiplot layout " << n << ",1 title " << GnuplotQuote(f->meta.title) << " font ',12'\n";
  int col = 2;
  for (int i = 0; i < n; ++i) {
    const Panel& p = f->panels[static_cast<size_t>(i)];
    std::string clipped;
    s << "unset logscale y\n" << YAxis(p, t, &clipped);
    s << "unset label 99\n";
    if (!clipped.empty()) {
      s << "set label 99 " << GnuplotQuote(clipped) << " at graph 0.99, graph 0.9 right front boxed tc rgb '#b00000' font ',9'\n";
      f->meta.clipped.push_back(p.ylabel + ": " + clipped);
    }
    s << "set ylabel " << GnuplotQuote(p.ylabel) << "\n";
    s << "set xlabel " << GnuplotQuote(i == n - 1 ? "t [s]" : "") << "\n";
    s << "plot ";
    bool first = true;
    auto sep = [&]() {
      if (!first) s << ", \\\n     ";
      first = false;
    };
    for (size_t k = 0; i == 0 && k < std::size(kPhaseStyles); ++k) {
      if (!has_phase[k]) continue;
      sep();
      s << "keyentry with boxes fc rgb '" << kPhaseStyles[k].fill << "' fs solid 1.0 title '" << kPhaseStyles[k].state
        << "'";
    }
    for (const auto& l : p.lines) {
      if (l.fill_negative) {
        sep();
        s << GnuplotQuote(data.string()) << " using 1:(column(" << col << ") < 0 ? column(" << col
          << ") : (column(" << col << ") == column(" << col
          << ") ? 0 : NaN)) with filledcurves y=0 fc rgb '#f08080' fs solid 0.6 title 'below 0'";
      }
      sep();
      s << GnuplotQuote(data.string()) << " using 1:" << col << " with lines " << l.style << " title "
        << GnuplotQuote(l.title);
      ++col;
    }
    s << "\n";
  }
  s << "unset multiplot\n";
  Draw(gnuplot, work_dir, f->meta.id, s.str(), &f->meta);
}

// ---- the figures ----

std::string PhaseNote(bool from_summary) {
  return std::string(" Shaded: the safety layer's phases, scaling (blue), impedance or avoidance (red), the "
                     "shield's failsafe (orange) and standstill (grey)") +
         (from_summary ? " from summary.json." : " from the state column (summary.json has no phases).");
}

std::string ValidityNote(const Timeseries& ts) {
  return ts.has_validity() ? " Gaps: the leader had no valid operator estimate (operator_valid = 0)." : "";
}

TimeFigure Fig6(const RunFolder& run, const Timeseries& ts) {
  TimeFigure f;
  f.panel_height = 380;
  f.meta = {"fig6", "Safety function f and its threshold f_min (the paper's Fig. 6)", "", {}, {}, std::nullopt};
  Panel p;
  p.ylabel = "f";
  AddLine(&p, "f", ts.BeliefColumn("f", &f.meta), Style(0, 2));
  std::vector<double> fmin = run.timeseries.Has("f_min") ? ts.Column("f_min", &f.meta) : std::vector<double>{};
  if (fmin.empty() && run.summary.f_min) fmin.assign(ts.t().size(), *run.summary.f_min);
  AddLine(&p, "f_min", fmin, Style(1, 2, 2));
  f.panels.push_back(p);
  f.meta.caption = "The safety function (17)-(18) the leader evaluates from its estimate of the operator, and the "
                   "threshold f_min it keeps f above: trajectory scaling holds f at f_min; impedance avoidance "
                   "takes over when scaling cannot." + PhaseNote(run.summary.phases.has_value()) + ValidityNote(ts);
  return f;
}

TimeFigure Fig7(const RunFolder& run, const Timeseries& ts) {
  TimeFigure f;
  f.meta = {"fig7", "Time scaling: Ds = s_r - s_n and its derivatives (the paper's Fig. 7)", "", {}, {}, std::nullopt};
  f.panel_height = 230;
  const char* names[] = {"ds", "ds_dot", "ds_ddot"};
  const char* labels[] = {"Ds [s]", "Ds_dot [-]", "Ds_ddot [1/s]"};
  for (int i = 0; i < 3; ++i) {
    Panel p;
    p.ylabel = labels[i];
    AddLine(&p, std::string(names[i]), ts.Column(names[i], &f.meta), Style(i, 2));
    f.panels.push_back(p);
  }
  f.meta.caption = "How far the reference s_r lags the nominal path parameter s_n (Ds < 0: behind), and its rate "
                   "and acceleration; Ds returns to 0 when the cell has caught up." +
                   PhaseNote(run.summary.phases.has_value());
  return f;
}

TimeFigure Fig9(const RunFolder& run, const Timeseries& ts) {
  TimeFigure f;
  f.meta = {"fig9", "Operator distance d and its derivatives (the paper's Fig. 9)", "", {}, {}, std::nullopt};
  f.panel_height = 230;
  const char* names[] = {"d", "d_dot", "d_ddot"};
  const char* labels[] = {"d [m]", "d_dot [m/s]", "d_ddot [m/s^2]"};
  for (int i = 0; i < 3; ++i) {
    Panel p;
    p.ylabel = labels[i];
    AddLine(&p, std::string(names[i]), ts.BeliefColumn(names[i], &f.meta), Style(i, 2));
    f.panels.push_back(p);
  }
  f.meta.caption = "The distance the controller uses: between the load's reference centroid p_r and its estimate "
                   "of the operator's chest, with its rate and acceleration (the safety function's inputs)." +
                   PhaseNote(run.summary.phases.has_value()) + ValidityNote(ts);
  return f;
}

TimeFigure Fig10(const RunFolder& run, const Timeseries& ts) {
  TimeFigure f;
  f.meta = {"fig10", "Task and observer errors (the paper's Fig. 10), log scale", "", {}, {}, std::nullopt};
  f.panel_height = 260;
  const char* names[] = {"task_error", "observer_error"};
  const char* labels[] = {"task error", "observer error"};
  for (int i = 0; i < 2; ++i) {
    Panel p;
    p.ylabel = labels[i];
    std::vector<double> v = ts.Column(names[i], &f.meta);
    for (double& x : v) {
      if (!(x > 0.0)) x = kNaN;  // log scale: a zero is off the chart
    }
    if (!v.empty() && !AnyFinite(v)) {
      f.meta.not_recorded.push_back(std::string(names[i]) + " (no positive value for a log scale)");
      v.clear();
    }
    AddLine(&p, std::string(names[i]), v, Style(i == 0 ? 0 : 4, 1.5));
    p.log_y = true;
    f.panels.push_back(p);
  }
  f.meta.caption = "The norm of the task error (the formation's task against its reference) and of the "
                   "distributed observer's error (every agent's estimate of the cell's state); both converge "
                   "to the chatter floor of the sign-based estimator." + PhaseNote(run.summary.phases.has_value());
  return f;
}

TimeFigure ClearanceFigure(const RunFolder& run, const Timeseries& ts) {
  TimeFigure f;
  f.meta = {"clearance", "True clearance to the operator against the controller's d", "", {}, {}, std::nullopt};
  f.panel_height = 280;
  // The operator against the robots and the load: the whole run, then the
  // close range where the clearance matters.
  Panel all;
  all.ylabel = "distance [m]";
  all.y_lo = 0.0;
  // clr_human as a wide translucent band under the per-robot lines it is the minimum of.
  AddLine(&all, "clr_human (true)", ts.Column("clr_human", &f.meta), "lw 6 lc rgb '#90d62728'");
  int c = 2;
  std::vector<std::string> robots;
  for (const auto& w : run.summary.cell.workers) robots.push_back("clr_" + w);
  if (robots.empty()) {
    // Without cell.workers, the clr_<worker> columns the file has.
    for (const auto& h : run.timeseries.header) {
      if (h.rfind("clr_", 0) == 0 && h != "clr_human" && h != "clr_load" && h != "clr_station" && h != "clr_pair_a" &&
          h != "clr_pair_b") {
        robots.push_back(h);
      }
    }
  }
  for (const auto& r : robots) AddLine(&all, r, ts.Column(r, &f.meta), Style(c++, 1.2));
  AddLine(&all, "clr_load", ts.Column("clr_load", &f.meta), Style(5, 1.2, 4));
  // d only beside a true clearance: alone it would answer a question the figure does not ask.
  if (!all.lines.empty()) AddLine(&all, "d (controller)", ts.BeliefColumn("d", &f.meta), Style(0, 1.5, 2));
  f.panels.push_back(all);
  Panel close = all;
  close.ylabel = "close range [m]";
  close.y_hi = 1.5;
  // Only worth a panel when some clearance comes that close.
  double lowest = std::numeric_limits<double>::infinity();
  for (const auto& l : all.lines) {
    if (l.title.rfind("d ", 0) == 0) continue;
    for (const double v : l.y) {
      if (std::isfinite(v)) lowest = std::min(lowest, v);
    }
  }
  if (lowest < 1.5) {
    close.lines.erase(std::remove_if(close.lines.begin(), close.lines.end(),
                                     [](const Line& l) { return l.title.rfind("d ", 0) == 0; }),
                      close.lines.end());
    f.panels.push_back(close);
  }
  Panel st;
  st.ylabel = "robot-station [m]";
  st.y_lo = 0.0;
  AddLine(&st, "clr_station (true)", ts.Column("clr_station", &f.meta), Style(7, 1.5));
  f.panels.push_back(st);
  const auto& cl = run.summary.clearance;
  if (cl.human.t_s) f.markers.push_back({*cl.human.t_s, "worst clearance"});
  f.meta.caption = "clr_human is the true smallest distance between the operator's body and any robot link or "
                   "load (link level), per robot clr_<worker>, and clr_load the carried load's; d (dashed) is what "
                   "the controller acts on, measured from the load's reference centroid to its estimate of the "
                   "chest, so it is always larger. The second panel shows the same clearances below 1.5 m, the "
                   "third the closest robot-station distance. Gaps: the clearance was unknown on that tick (never "
                   "drawn as 0)." + PhaseNote(run.summary.phases.has_value());
  return f;
}

TimeFigure SsmFigure(const RunFolder& run, const Timeseries& ts) {
  TimeFigure f;
  f.meta = {"ssm", "Speed and separation monitoring: margin = clearance - S_p", "", {}, {}, std::nullopt};
  f.panel_height = 260;
  Panel a;
  a.ylabel = "distance [m]";
  AddLine(&a, "clr_human (true)", ts.Column("clr_human", &f.meta), Style(1, 2));
  AddLine(&a, "S_p", ts.Column("ssm_sp", &f.meta), Style(4, 2, 2));
  a.y_lo = 0.0;
  f.panels.push_back(a);
  Panel m;
  m.ylabel = "margin [m]";
  std::vector<double> margin = ts.Column("ssm_margin", &f.meta);
  if (!margin.empty()) {
    m.lines.push_back({"ssm_margin", margin, Style(0, 2), true, false});
    m.lines.push_back({"0", std::vector<double>(margin.size(), 0.0), "lw 1 lc rgb '#000000'", false, true});
  }
  f.panels.push_back(m);
  Panel v;
  v.ylabel = "speed toward [m/s]";
  AddLine(&v, "v_r_toward (robot)", ts.Column("v_r_toward", &f.meta), Style(2, 1.5));
  AddLine(&v, "v_h_toward (operator)", ts.Column("v_h_toward", &f.meta), Style(3, 1.5));
  f.panels.push_back(v);
  const auto& ssm = run.summary.ssm;
  if (ssm.worst_t_s) f.markers.push_back({*ssm.worst_t_s, "worst margin"});
  f.meta.caption = "S_p is the protective separation distance of ISO/TS 15066 for the speeds at that tick "
                   "(parameters in the table below), for the robot-operator pair with the smallest margin; the "
                   "margin is the true clearance minus S_p, a violation where it is below 0 (filled red); the "
                   "last panel has the speeds toward each other that S_p is computed from (> 0: closing). "
                   "Gaps: unknown." + PhaseNote(run.summary.phases.has_value());
  return f;
}

TimeFigure OperatorFigure(const RunFolder& run, const Timeseries& ts) {
  TimeFigure f;
  f.meta = {"operator", "The operator: true chest position against the leader's estimate", "", {}, {}, std::nullopt};
  f.panel_height = 240;
  const char* axes[] = {"x", "y"};
  std::vector<double> tx, ty, ex, ey;
  for (int i = 0; i < 2; ++i) {
    Panel p;
    p.ylabel = std::string(axes[i]) + " [m]";
    std::vector<double> truth = ts.Column(std::string("p_o_true_") + axes[i], &f.meta);
    std::vector<double> est = ts.BeliefColumn(std::string("p_o_") + axes[i], &f.meta);
    (i == 0 ? tx : ty) = truth;
    (i == 0 ? ex : ey) = est;
    AddLine(&p, std::string("p_o_true_") + axes[i] + " (truth)", truth, Style(0, 2.5));
    AddLine(&p, std::string("p_o_") + axes[i] + " (estimate)", est, Style(3, 1.5, 2));
    f.panels.push_back(p);
  }
  if (!tx.empty() && !ty.empty() && !ex.empty() && !ey.empty()) {
    Panel e;
    e.ylabel = "error [m]";
    std::vector<double> err(tx.size());
    for (size_t i = 0; i < err.size(); ++i) err[i] = std::hypot(ex[i] - tx[i], ey[i] - ty[i]);
    AddLine(&e, "|estimate - truth| (x-y)", err, Style(1, 1.5));
    e.y_lo = 0.0;
    f.panels.push_back(e);
  }
  std::string mode = run.summary.perception.mode ? " (perception: " + *run.summary.perception.mode + ")" : "";
  f.meta.caption = "What the leader believes about the operator" + mode +
                   " against where she is; the horizontal error is the distance between the two." + ValidityNote(ts);
  return f;
}

// ---- x-y figures ----

struct Range2 {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  void Add(double x, double y) {
    if (!std::isfinite(x) || !std::isfinite(y)) return;
    x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
  }
  bool valid() const { return x1 >= x0 && y1 >= y0; }
  // Ranges padded by `pad`, the shorter side widened to at least half the
  // longer (a straight path is not drawn as a sliver).
  std::string Set(double pad) const {
    double a0 = x0 - pad, a1 = x1 + pad, b0 = y0 - pad, b1 = y1 + pad;
    const double w = a1 - a0, h = b1 - b0;
    if (h < 0.5 * w) b0 -= 0.5 * (0.5 * w - h), b1 += 0.5 * (0.5 * w - h);
    if (w < 0.5 * h) a0 -= 0.5 * (0.5 * h - w), a1 += 0.5 * (0.5 * h - w);
    return "set xrange [" + Num(a0) + ":" + Num(a1) + "]\nset yrange [" + Num(b0) + ":" + Num(b1) + "]\n";
  }
};

void Fig8(const Timeseries& ts, const std::string& gnuplot, const fs::path& work_dir,
          ReportFigure* fig) {
  *fig = {"fig8", "Nominal and reference centroid paths, top view (the paper's Fig. 8)", "", {}, {}, std::nullopt};
  const auto nx = ts.Column("p_n_x", fig), ny = ts.Column("p_n_y", fig);
  const auto rx = ts.Column("p_r_x", fig), ry = ts.Column("p_r_y", fig);
  fig->caption = "The load's centroid path: nominal p_n (where the task would be without the operator) and "
                 "reference p_r (where the safety layer sends it); they differ where impedance avoidance leaves "
                 "the path. x east, y north, metres.";
  const bool have_n = !nx.empty() && !ny.empty(), have_r = !rx.empty() && !ry.empty();
  if (!have_n && !have_r) return;
  const std::vector<double> none(ts.t().size(), kNaN);
  const fs::path data = work_dir / "fig8.dat";
  WriteGnuplotData(data, {have_n ? &nx : &none, have_n ? &ny : &none, have_r ? &rx : &none, have_r ? &ry : &none});
  Range2 r;
  for (size_t i = 0; i < none.size(); ++i) {
    if (have_n) r.Add(nx[i], ny[i]);
    if (have_r) r.Add(rx[i], ry[i]);
  }
  std::ostringstream s;
  s << Terminal(1000, 640, work_dir / "fig8.png");
  s << "set size ratio -1\nset key outside right top vertical Left reverse samplen 2.5\n" << r.Set(0.4);
  s << "set xlabel 'x [m]'\nset ylabel 'y [m]'\nset title " << GnuplotQuote(fig->title) << " font ',12'\n";
  s << "plot ";
  bool first = true;
  if (have_n) {
    s << GnuplotQuote(data.string()) << " using 1:2 with lines " << Style(0, 3, 2) << " title 'nominal p_n'";
    first = false;
  }
  if (have_r) {
    s << (first ? "" : ", ") << GnuplotQuote(data.string()) << " using 3:4 with lines " << Style(1, 1.5)
      << " title 'reference p_r'";
  }
  s << "\n";
  Draw(gnuplot, work_dir, "fig8", s.str(), fig);
}

const char* StationColor(const std::string& kind) {
  if (kind == "picking") return "#9ecae1";
  if (kind == "depositing") return "#a1d99b";
  if (kind == "operator_base") return "#fdd0a2";
  return "#d9d9d9";
}

void TopView(const RunFolder& run, const Timeseries& ts, const std::string& gnuplot, const fs::path& work_dir,
             ReportFigure* fig) {
  *fig = {"topview", "The cell from above: paths, stations, occluders, watchers and the worst clearance", "", {}, {}, std::nullopt};
  const auto& cell = run.summary.cell;
  const auto& cl = run.summary.clearance;
  if (!cell.recorded) fig->not_recorded.push_back("cell (no cell in summary.json: floor, stations, watchers)");
  else if (!cell.floor_size) fig->not_recorded.push_back("cell.floor_size");
  const auto rx = ts.Column("p_r_x", fig), ry = ts.Column("p_r_y", fig);
  const auto ox = ts.Column("p_o_true_x", fig), oy = ts.Column("p_o_true_y", fig);
  const bool have_r = !rx.empty() && !ry.empty(), have_o = !ox.empty() && !oy.empty();
  if (!cl.witness_robot_W || !cl.witness_human_W) {
    fig->not_recorded.push_back("clearance.min_human_witness_robot/_human (no worst-clearance marker)");
  }

  Range2 r;
  if (cell.floor_size) {
    r.Add(-0.5 * (*cell.floor_size)[0], -0.5 * (*cell.floor_size)[1]);
    r.Add(0.5 * (*cell.floor_size)[0], 0.5 * (*cell.floor_size)[1]);
  }
  for (const auto& st : cell.stations) r.Add(st.x, st.y);
  for (const auto& oc : cell.occluders) r.Add(oc.x, oc.y);
  for (const auto& w : cell.watchers) r.Add(w.x, w.y);
  for (size_t i = 0; i < rx.size() && i < ry.size(); ++i) r.Add(rx[i], ry[i]);
  for (size_t i = 0; i < ox.size() && i < oy.size(); ++i) r.Add(ox[i], oy[i]);
  if (!r.valid()) return;

  const std::vector<double> none(ts.t().size(), kNaN);
  const fs::path data = work_dir / "topview.dat";
  WriteGnuplotData(data, {have_r ? &rx : &none, have_r ? &ry : &none, have_o ? &ox : &none, have_o ? &oy : &none});

  std::ostringstream s;
  s << Terminal(1000, 660, work_dir / "topview.png");
  s << "set size ratio -1\nset key outside right top vertical Left reverse samplen 2 spacing 1.3\n" << r.Set(0.7);
  s << "set style textbox opaque noborder\n";
  s << "set xlabel 'x [m]'\nset ylabel 'y [m]'\nset title " << GnuplotQuote(fig->title) << " font ',12'\n";
  int obj = 1, label = 1;
  if (cell.floor_size) {
    const double fx = 0.5 * (*cell.floor_size)[0], fy = 0.5 * (*cell.floor_size)[1];
    s << "set object " << obj++ << " rect from " << Num(-fx) << "," << Num(-fy) << " to " << Num(fx) << "," << Num(fy)
      << " behind fc rgb '#f6f6f2' fs solid 1.0 border lc rgb '#888888' lw 1.5\n";
  }
  // Stations: solid ones as squares of their size with their names; the
  // others (operator bases, path waypoints) as markers.
  std::vector<double> wpx, wpy, bsx, bsy;
  for (const auto& st : cell.stations) {
    if (!st.size) {
      const bool base = st.kind == "operator_base";
      (base ? bsx : wpx).push_back(st.x), (base ? bsy : wpy).push_back(st.y);
      s << "set label " << label++ << " " << GnuplotQuote(base ? st.name + " (operator base)" : st.name) << " at "
        << Num(st.x) << "," << Num(st.y) << " left offset 1.0,0.7 tc rgb '" << (base ? "#8a4b00" : "#777777")
        << "' font ',9'\n";
      continue;
    }
    s << "set object " << obj++ << " rect center " << Num(st.x) << "," << Num(st.y) << " size " << Num(*st.size) << ","
      << Num(*st.size) << " fc rgb '" << StationColor(st.kind) << "' fs solid 1.0 border lc rgb '#555555' lw 1\n";
    s << "set label " << label++ << " " << GnuplotQuote(st.name + " (" + st.kind + ")") << " at " << Num(st.x) << ","
      << Num(st.y + 0.5 * *st.size) << " center offset 0,0.9 font ',9'\n";
  }
  // Occluders: their footprints, dark grey, with their names.
  for (const auto& oc : cell.occluders) {
    const double c = std::cos(oc.yaw_deg * M_PI / 180.0), sn = std::sin(oc.yaw_deg * M_PI / 180.0);
    s << "set object " << obj++ << " polygon";
    for (int k = 0; k <= 4; ++k) {
      const double u = (k % 4 == 0 || k % 4 == 3 ? -0.5 : 0.5) * oc.size_x, v = (k % 4 < 2 ? -0.5 : 0.5) * oc.size_y;
      s << (k == 0 ? " from " : " to ") << Num(oc.x + c * u - sn * v) << "," << Num(oc.y + sn * u + c * v);
    }
    s << " fc rgb '#73695f' fs solid 1.0 border lc rgb '#444444' lw 1\n";
    s << "set label " << label++ << " " << GnuplotQuote(oc.name + " (occluder)") << " at " << Num(oc.x) << ","
      << Num(oc.y) << " center offset 0,-1.4 font ',9'\n";
  }
  for (const auto& w : cell.watchers) {
    char z[32];
    std::snprintf(z, sizeof(z), " (z %.1f m)", w.z);
    s << "set label " << label++ << " " << GnuplotQuote(w.name + z) << " at " << Num(w.x) << "," << Num(w.y)
      << " left offset 1.2,0 tc rgb '#444444' font ',9'\n";
  }
  std::vector<double> wax, way;
  for (const auto& w : cell.watchers) wax.push_back(w.x), way.push_back(w.y);
  // One small file per group of markers.
  auto points = [&](const std::string& name, const std::vector<double>& x, const std::vector<double>& y) {
    const fs::path p = work_dir / ("topview_" + name + ".dat");
    WriteGnuplotData(p, {&x, &y});
    return GnuplotQuote(p.string());
  };
  std::vector<double> witness_x, witness_y;
  if (cl.witness_robot_W && cl.witness_human_W) {
    witness_x = {(*cl.witness_robot_W)[0], (*cl.witness_human_W)[0]};
    witness_y = {(*cl.witness_robot_W)[1], (*cl.witness_human_W)[1]};
  }
  if (cl.witness_robot_W && cl.witness_human_W) {
    std::string text = "worst clearance";
    if (cl.human.min_m) text += " " + Num(std::round(*cl.human.min_m * 1000.0) / 1000.0) + " m";
    if (cl.human.t_s) text += " at t = " + Num(std::round(*cl.human.t_s * 100.0) / 100.0) + " s";
    s << "set label " << label++ << " " << GnuplotQuote(text) << " at " << Num((*cl.witness_human_W)[0]) << ","
      << Num((*cl.witness_human_W)[1]) << " left offset 1.5,-1.2 boxed front tc rgb '#b00000' font ',10'\n";
  }
  s << "plot ";
  std::vector<std::string> items;
  if (have_r) {
    items.push_back(GnuplotQuote(data.string()) + " using 1:2 with lines " + Style(0, 2) + " title 'reference path p_r'");
  }
  if (have_o) {
    items.push_back(GnuplotQuote(data.string()) + " using 3:4 with lines " + Style(3, 1.5) +
                    " title 'operator (true chest)'");
  }
  if (!wpx.empty()) {
    items.push_back(points("waypoints", wpx, wpy) + " using 1:2 with points pt 1 ps 1.5 lc rgb '#777777' title 'waypoint'");
  }
  if (!bsx.empty()) {
    items.push_back(points("bases", bsx, bsy) + " using 1:2 with points pt 13 ps 1.8 lc rgb '#e6550d' title 'operator base'");
  }
  if (!wax.empty()) {
    items.push_back(points("watchers", wax, way) + " using 1:2 with points pt 9 ps 2 lc rgb '#444444' title 'watcher'");
  }
  if (cl.witness_robot_W && cl.witness_human_W) {
    items.push_back(points("witness", witness_x, witness_y) +
                    " using 1:2 with linespoints pt 7 ps 1.3 lw 2 lc rgb '#b00000' title 'worst clearance (closest points)'");
  }
  if (items.empty()) items.push_back("NaN notitle");
  for (size_t i = 0; i < items.size(); ++i) s << (i ? ", \\\n     " : "") << items[i];
  s << "\n";
  fig->caption = "x east, y north, metres; the floor as recorded (cell.floor_size, centred at the origin), "
                 "stations with a solid as their square tops (operator bases and path waypoints as markers), occluders (dark grey footprints), watcher cameras (triangles, mounting height in brackets), the "
                 "load's reference path, the operator's true path, and the two closest points of the worst "
                 "clearance between the operator and a robot or load.";
  Draw(gnuplot, work_dir, "topview", s.str(), fig);
}

}  // namespace

std::vector<ReportFigure> DrawReportFigures(const RunFolder& run, const std::string& gnuplot,
                                            const fs::path& work_dir) {
  const Timeseries ts(run);
  std::vector<ReportFigure> out;
  if (!run.timeseries.present) {
    // Only the top view can be drawn from summary.json alone.
    ReportFigure top;
    TopView(run, ts, gnuplot, work_dir, &top);
    out.push_back(top);
    return out;
  }
  const std::vector<PhaseRecord> phases = Phases(run, ts.t());
  auto time_figure = [&](TimeFigure f) {
    DrawTimeFigure(&f, ts.t(), phases, gnuplot, work_dir);
    out.push_back(f.meta);
  };
  time_figure(Fig6(run, ts));
  time_figure(Fig7(run, ts));
  ReportFigure f8;
  Fig8(ts, gnuplot, work_dir, &f8);
  out.push_back(f8);
  time_figure(Fig9(run, ts));
  time_figure(Fig10(run, ts));
  time_figure(ClearanceFigure(run, ts));
  time_figure(SsmFigure(run, ts));
  time_figure(OperatorFigure(run, ts));
  ReportFigure top;
  TopView(run, ts, gnuplot, work_dir, &top);
  out.push_back(top);
  return out;
}

}  // namespace safecell::validation
