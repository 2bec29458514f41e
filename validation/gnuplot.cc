#include "validation/gnuplot.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

extern char** environ;

namespace safecell::validation {

namespace fs = std::filesystem;

void RunGnuplot(const std::string& executable, const fs::path& script) {
  const fs::path log = fs::path(script.string() + ".log");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  const std::string script_path = fs::absolute(script).string();
  std::vector<char*> argv = {const_cast<char*>(executable.c_str()), const_cast<char*>(script_path.c_str()), nullptr};

  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, executable.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) {
    throw GnuplotError("cannot start '" + executable + "' (" + std::strerror(rc) +
                       "): the report's figures need gnuplot with the pngcairo terminal; install the Debian "
                       "package gnuplot-nox (apt-get install gnuplot-nox, or tools/setup.sh)");
  }
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw GnuplotError(std::string("waiting for gnuplot failed: ") + std::strerror(errno));
  }
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return;

  std::ifstream in(log);
  std::stringstream messages;
  messages << in.rdbuf();
  std::string text = messages.str();
  if (text.size() > 2000) text = text.substr(0, 2000) + "...";
  if (WIFEXITED(status) && WEXITSTATUS(status) == 127) {
    throw GnuplotError("'" + executable + "' could not be run: install the Debian package gnuplot-nox (" + text + ")");
  }
  throw GnuplotError("gnuplot failed on " + script_path +
                     (WIFEXITED(status) ? " (exit status " + std::to_string(WEXITSTATUS(status)) + ")"
                                        : std::string(" (killed by a signal)")) +
                     ":\n" + text);
}

std::string GnuplotQuote(const std::string& text) {
  std::string out = "'";
  for (const char c : text) {
    if (c == '\'') out += "''";
    else if (c == '\n') out += ' ';
    else out += c;
  }
  return out + "'";
}

void WriteGnuplotData(const fs::path& path, const std::vector<const std::vector<double>*>& columns) {
  std::ofstream out(path);
  if (!out) throw GnuplotError("cannot write gnuplot's data file '" + path.string() + "'");
  const size_t n = columns.empty() ? 0 : columns.front()->size();
  for (const auto* c : columns) {
    if (c->size() != n) {
      throw std::logic_error("WriteGnuplotData: columns of different sizes: expected " + std::to_string(n) +
                             ", got " + std::to_string(c->size()));
    }
  }
  char buf[32];
  for (size_t i = 0; i < n; ++i) {
    for (size_t k = 0; k < columns.size(); ++k) {
      const double v = (*columns[k])[i];
      if (std::isfinite(v)) {
        std::snprintf(buf, sizeof(buf), "%.9g", v);
        out << (k ? " " : "") << buf;
      } else {
        out << (k ? " NaN" : "NaN");
      }
    }
    out << '\n';
  }
  if (!out) throw GnuplotError("writing gnuplot's data file '" + path.string() + "' failed (disk full?)");
}

}  // namespace safecell::validation
