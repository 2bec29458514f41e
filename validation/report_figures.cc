// The report's figures, one function a figure: the paper's Figs. 6-10 for
// this run, then the validation's (clearance, SSM margin, operator truth
// against belief), and the top view (report_topview.cc); drawn with the
// time plots of report_plot.h, so every figure shares one style, one data
// writer and one gap convention.

#include "validation/report_figures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "validation/gnuplot.h"
#include "validation/report_plot.h"
#include "validation/report_topview.h"

namespace safecell::validation {

namespace fs = std::filesystem;
using namespace plot;

namespace {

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
