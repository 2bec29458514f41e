// replay.html: a self-contained page that plays a replay's .glb: the file
// embedded (base64, as the report embeds its images: validation/html.h) and
// three.js inlined from Debian's libjs-three, so that it opens from disk
// with no network. Play / pause,
// speed, a time slider, the markers as buttons that jump to their moment,
// and #t=SECONDS in the URL to open paused at a moment (the tests'
// screenshots). Mouse: orbit, zoom, pan (OrbitControls).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "runner/replay.h"
#include "validation/html.h"

namespace safecell::runner {
namespace {

std::string Script(const std::string& three_dir, const std::string& rel) {
  const std::filesystem::path p = std::filesystem::path(three_dir) / rel;
  std::ifstream in(p, std::ios::binary);
  if (!in) {
    throw ReplayError("replay: three.js is missing: cannot read '" + p.string() +
                      "' (apt-get install libjs-three, or write the page without it: --no-html)");
  }
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  // Inside <script>, a literal "</script" would end the element.
  for (size_t at = text.find("</script"); at != std::string::npos; at = text.find("</script", at + 2)) {
    text.replace(at, 2, "<\\/");
  }
  return "<script>/* " + rel + " (libjs-three) */\n" + text + "\n</script>\n";
}

std::string JsString(const std::string& s) {
  std::string out = "\"";
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '<') {
      out += "\\u003c";
      continue;
    }
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}

const char* kPage = R"HTML(
<style>
  html, body { margin: 0; height: 100%; font: 13px/1.35 system-ui, sans-serif; background: #f4f5f7; color: #222; }
  #view { position: absolute; top: 0; left: 0; right: 0; bottom: 118px; }
  #bar { position: absolute; left: 0; right: 0; bottom: 0; height: 118px; padding: 8px 14px; box-sizing: border-box;
         background: #fff; border-top: 1px solid #ccd; }
  #bar h1 { font-size: 14px; margin: 0 0 6px; }
  #row { display: flex; gap: 10px; align-items: center; }
  #slider { flex: 1; }
  #clock { font-variant-numeric: tabular-nums; min-width: 110px; }
  #markers { max-height: 44px; overflow-y: auto; }
  #markers button { margin: 6px 6px 0 0; border: 1px solid #d33; background: #fff3f3; border-radius: 4px; cursor: pointer; }
  #status { color: #a00; }
</style>
<div id="view"></div>
<div id="bar">
  <h1 id="title"></h1>
  <div id="row">
    <button id="play">Pause</button>
    <select id="speed"><option>0.25</option><option>0.5</option><option selected>1</option><option>2</option>
      <option>5</option></select>
    <input id="slider" type="range" min="0" step="0.01" value="0">
    <span id="clock">t = 0.00 s</span>
    <span id="status"></span>
  </div>
  <div id="markers"></div>
</div>
<script>
(function () {
  const title = document.getElementById('title');
  title.textContent = REPLAY.title;
  document.title = 'safecell replay: ' + REPLAY.title;
  const view = document.getElementById('view');
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(window.devicePixelRatio || 1);
  view.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xf4f5f7);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x667788, 0.9));
  const sun = new THREE.DirectionalLight(0xffffff, 0.7);
  sun.position.set(6, 12, 8);
  scene.add(sun);
  const camera = new THREE.PerspectiveCamera(45, 1, 0.05, 200);
  camera.position.set(0, 13, 13);  // y-up: the cell's floor is the x-z plane here
  const controls = new THREE.OrbitControls(camera, renderer.domElement);
  controls.target.set(0, 0.8, 0);
  controls.update();
  function resize() {
    const w = view.clientWidth, h = view.clientHeight;
    renderer.setSize(w, h);
    camera.aspect = w / Math.max(h, 1);
    camera.updateProjectionMatrix();
  }
  window.addEventListener('resize', resize);
  resize();

  const slider = document.getElementById('slider'), clock = document.getElementById('clock');
  const play = document.getElementById('play'), speed = document.getElementById('speed');
  slider.max = REPLAY.duration.toFixed(2);
  let mixer = null, playing = true, t = 0, last = null;
  function show(time) {
    t = Math.min(Math.max(time, 0), REPLAY.duration);
    if (mixer) mixer.setTime(t);
    slider.value = t.toFixed(2);
    clock.textContent = 't = ' + t.toFixed(2) + ' s';
    renderer.render(scene, camera);
  }
  function pause(p) { playing = !p; play.textContent = playing ? 'Pause' : 'Play'; last = null; }
  play.onclick = () => pause(playing);
  slider.oninput = () => { pause(true); show(parseFloat(slider.value)); };
  const markers = document.getElementById('markers');
  REPLAY.markers.forEach((m) => {
    const b = document.createElement('button');
    b.textContent = m.name.replace(/^marker: /, '');
    b.onclick = () => { pause(true); show(m.t); };
    markers.appendChild(b);
  });
  function tick(now) {
    if (playing && mixer) {
      if (last !== null) {
        let next = t + (now - last) / 1000 * parseFloat(speed.value);
        if (next > REPLAY.duration) next = 0;
        show(next);
      }
      last = now;
    } else {
      renderer.render(scene, camera);
    }
    requestAnimationFrame(tick);
  }
  const bytes = Uint8Array.from(atob(REPLAY.glb), (c) => c.charCodeAt(0));
  new THREE.GLTFLoader().parse(bytes.buffer, '', (gltf) => {
    scene.add(gltf.scene);
    mixer = new THREE.AnimationMixer(gltf.scene);
    gltf.animations.forEach((clip) => mixer.clipAction(clip).play());
    const hash = /[#&]t=([0-9.]+)/.exec(location.hash);
    if (hash) { pause(true); show(parseFloat(hash[1])); } else { show(0); }
    document.body.dataset.ready = 'yes';
    requestAnimationFrame(tick);
  }, (err) => { document.getElementById('status').textContent = 'could not read the replay: ' + err; });
})();
</script>
</body></html>
)HTML";

}  // namespace

std::string ReplayHtml(const std::string& glb, const std::string& title, const std::vector<ReplayMarker>& markers,
                       double duration, const std::string& three_dir) {
  std::ostringstream page;
  page << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>safecell replay: "
       << validation::Esc(title) << "</title>\n</head><body>\n"
       << Script(three_dir, "build/three.min.js") << Script(three_dir, "examples/js/loaders/GLTFLoader.js")
       << Script(three_dir, "examples/js/controls/OrbitControls.js");
  char dur[64];
  std::snprintf(dur, sizeof(dur), "%.6f", duration);
  page << "<script>\nconst REPLAY = {\n  title: " << JsString(title) << ",\n  duration: " << dur
       << ",\n  markers: [";
  for (size_t i = 0; i < markers.size(); ++i) {
    char t[64];
    std::snprintf(t, sizeof(t), "%.6f", markers[i].t);
    page << (i ? ", " : "") << "{name: " << JsString(markers[i].name) << ", t: " << t << "}";
  }
  page << "],\n  glb: \"" << validation::Base64(glb) << "\"\n};\n</script>\n" << kPage;
  return page.str();
}

}  // namespace safecell::runner
