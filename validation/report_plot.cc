// The report's time plots (report_plot.h): the y axis chosen from the data
// (NiceStep, YAxis), the phases shaded in their colours, the data written
// beside the script, gnuplot run.
#include "validation/report_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>

#include "validation/gnuplot.h"

namespace safecell::validation::plot {

namespace fs = std::filesystem;

namespace {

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

}  // namespace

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

std::string Style(int color, double width, int dash) {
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

}  // namespace safecell::validation::plot
