#pragma once
// The report's time plots (report_figures.cc draws its figures with them):
// a figure is panels stacked over the run's t, each panel its lines, the
// safety layer's phases shaded behind, drawn by gnuplot into a PNG. And the
// run's columns as the figures ask for them (Timeseries: what is absent or
// never known is noted in the figure that asked).

#include <filesystem>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "validation/report_figures.h"
#include "validation/run_reader.h"

namespace safecell::validation::plot {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string Num(double v);  // %.6g
bool AnyFinite(const std::vector<double>& v);
std::string ReadText(const std::filesystem::path& p);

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
std::vector<PhaseRecord> Phases(const RunFolder& run, const std::vector<double>& t);
// Adds the line unless y is empty (not recorded).
void AddLine(Panel* p, const std::string& title, std::vector<double> y, const std::string& style);
// A gnuplot line style: width, one of eight colours, a dash pattern.
std::string Style(int color, double width = 1.5, int dash = 1);
std::string Terminal(int width, int height, const std::filesystem::path& png);
// Runs `script` (id.gp in work_dir) and reads id.png into fig->png; throws GnuplotError.
void Draw(const std::string& gnuplot, const std::filesystem::path& work_dir, const std::string& id,
          const std::string& script, ReportFigure* fig);
// The figure's panels (the empty ones dropped) over t with the phases shaded.
void DrawTimeFigure(TimeFigure* f, const std::vector<double>& t, const std::vector<PhaseRecord>& phases,
                    const std::string& gnuplot, const std::filesystem::path& work_dir);

// The x-y figures' box.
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

}  // namespace safecell::validation::plot
