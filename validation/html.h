#pragma once
// What the HTML pages (the run's report, the sweep's page) share: text
// escaping, images embedded as base64, the check that every image rendered,
// a scratch folder for gnuplot.

#include <filesystem>
#include <string>

namespace safecell::validation {

// Text for HTML: & < > " ' escaped.
std::string Esc(const std::string& s);
// Bytes as base64 (for data: URLs).
std::string Base64(const std::string& bytes);
// The bytes start with the PNG signature.
bool IsPng(const std::string& bytes);
// A <script> that marks, once the page has loaded, every image that did not
// render (data-rendered on each <img>, counts on the element #image-check):
// what a reader's browser shows, checked by the tests in headless Chromium.
const char* ImageCheckScript();

// A temporary folder ("safecell_" + stem + random), removed when done unless kept.
class TempFolder {
 public:
  explicit TempFolder(bool keep, const std::string& stem = "report");
  ~TempFolder();
  TempFolder(const TempFolder&) = delete;
  TempFolder& operator=(const TempFolder&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  bool keep_;
  std::filesystem::path path_;
};

}  // namespace safecell::validation
