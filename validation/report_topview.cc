// The report's top view (report_topview.h), drawn by gnuplot.
#include "validation/report_topview.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "validation/gnuplot.h"

namespace safecell::validation {

namespace fs = std::filesystem;
using namespace plot;

namespace {

const char* StationColor(const std::string& kind) {
  if (kind == "picking") return "#9ecae1";
  if (kind == "depositing") return "#a1d99b";
  if (kind == "operator_base") return "#fdd0a2";
  return "#d9d9d9";
}

}  // namespace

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

}  // namespace safecell::validation
