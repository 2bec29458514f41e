#pragma once
// gnuplot as a subprocess: a script file in, PNG files out. Debian's
// gnuplot-nox has the pngcairo terminal the report's figures use.

#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace safecell::validation {

// gnuplot is not installed, or a script failed (the message says which and why).
class GnuplotError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Runs `executable script` and waits; gnuplot's messages go to SCRIPT.log.
// The script names its files by absolute paths. `executable` is looked up in
// PATH when it has no '/'. Throws GnuplotError when it cannot be started
// (naming the Debian package gnuplot-nox) or exits with an error (with
// gnuplot's own messages and the script's path).
void RunGnuplot(const std::string& executable, const std::filesystem::path& script);

// A string as a gnuplot single-quoted literal ('it''s').
std::string GnuplotQuote(const std::string& text);

// Writes columns as a whitespace-separated data file, one row per index:
// NaN where a value is unknown, which gnuplot leaves out and draws as a gap
// in a line (never as 0). All columns must have the same size.
void WriteGnuplotData(const std::filesystem::path& path, const std::vector<const std::vector<double>*>& columns);

}  // namespace safecell::validation
