#pragma once
// `safecell replay RUN_DIR --out FILE.glb`: a finished run as one animated
// glTF 2.0 file, and a page that plays it.
//
// The run is simulated again from its own folder (scenario.resolved.yaml
// with summary.json's seed, duration and perception mode): the same program
// gives the same run bit for bit, and the replay proves it by writing the
// timeseries rows again and comparing them with the folder's timeseries.csv,
// every row; a run made by another build that diverges is refused, naming
// the first row and column that differ. Every body of the world (the robots'
// links, the loads, the stations, the floor, each person's body parts) is a
// node of FILE.glb with a keyframe every 1/rate s (node animation, one
// channel per moving body, linear interpolation); markers are nodes shown
// around their moment: the run's minimum human clearance (its two witness
// points) and each critical contact (events.csv); the leader's estimate of
// each person's chest is a node shown while valid. Beside it, replay.html:
// the file embedded with three.js (Debian's libjs-three, inlined), with play,
// pause, a time slider, the markers as buttons, and #t=SECONDS in the URL
// for a given moment. Both are written as .part files renamed when whole.

#include <stdexcept>
#include <string>
#include <vector>

namespace safecell::runner {

// The run folder or the request cannot be replayed (exit 2).
class ReplayError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ReplayRequest {
  std::string run_dir;
  std::string out;       // FILE.glb
  double rate = 30.0;    // keyframes per second (rounded to a whole number of ticks)
  bool html = true;      // replay.html beside FILE.glb
};

struct ReplayMarker {
  std::string name;  // the node's name: "marker: ..." with its time
  double t = 0.0;    // s
};

struct ReplayInfo {
  double duration = 0.0, rate = 0.0;  // s, frames per second as written
  long frames = 0;
  int bodies = 0, animated = 0;       // nodes, nodes with a channel
  long triangles = 0;
  std::vector<ReplayMarker> markers;
  long rows_checked = 0;              // timeseries rows compared with the folder's (0: it has none)
  std::string glb_path, html_path;
  long glb_bytes = 0, html_bytes = 0;
};

// Throws ReplayError (bad input: exit 2) or std::runtime_error (a write failed).
ReplayInfo WriteReplay(const ReplayRequest& request);

// The page that plays `glb` (its bytes), with three.js read from `three_dir`
// (build/three.min.js, examples/js/loaders/GLTFLoader.js,
// examples/js/controls/OrbitControls.js). Throws ReplayError naming a missing file.
std::string ReplayHtml(const std::string& glb, const std::string& title, const std::vector<ReplayMarker>& markers,
                       double duration, const std::string& three_dir);

}  // namespace safecell::runner
