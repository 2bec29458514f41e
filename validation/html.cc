#include "validation/html.h"

#include <stdlib.h>

#include <stdexcept>
#include <system_error>

namespace safecell::validation {

namespace fs = std::filesystem;

std::string Esc(const std::string& s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string Base64(const std::string& bytes) {
  static const char* kTable = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += kTable[(v >> 18) & 63], out += kTable[(v >> 12) & 63], out += kTable[(v >> 6) & 63], out += kTable[v & 63];
  }
  if (i + 1 == bytes.size()) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    out += kTable[(v >> 18) & 63], out += kTable[(v >> 12) & 63], out += "==";
  } else if (i + 2 == bytes.size()) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8);
    out += kTable[(v >> 18) & 63], out += kTable[(v >> 12) & 63], out += kTable[(v >> 6) & 63], out += '=';
  }
  return out;
}

bool IsPng(const std::string& bytes) { return bytes.size() > 8 && bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0; }

const char* ImageCheckScript() {
  return R"(<script>
window.addEventListener('load', function () {
  var imgs = document.querySelectorAll('img'), broken = [];
  for (var i = 0; i < imgs.length; ++i) {
    var ok = imgs[i].complete && imgs[i].naturalWidth > 0;
    imgs[i].setAttribute('data-rendered', ok ? 'yes' : 'no');
    if (!ok) broken.push(imgs[i].alt);
  }
  var p = document.getElementById('image-check');
  p.setAttribute('data-images', String(imgs.length));
  p.setAttribute('data-broken', String(broken.length));
  p.textContent = broken.length ? ('Images: ' + broken.length + ' of ' + imgs.length + ' did not render: ' + broken.join('; '))
                                : ('Images: all ' + imgs.length + ' rendered in this browser.');
});
</script>
)";
}

TempFolder::TempFolder(bool keep, const std::string& stem) : keep_(keep) {
  std::string pattern = (fs::temp_directory_path() / ("safecell_" + stem + "_XXXXXX")).string();
  if (!mkdtemp(pattern.data())) throw std::runtime_error("cannot create a temporary folder in " + fs::temp_directory_path().string());
  path_ = pattern;
}

TempFolder::~TempFolder() {
  std::error_code ec;
  if (!keep_) fs::remove_all(path_, ec);
}

}  // namespace safecell::validation
