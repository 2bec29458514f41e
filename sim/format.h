#pragma once
// printf-style formatting for event details (one place for the whole module).

#include <cstdarg>
#include <cstdio>
#include <string>

namespace safecell::sim {

std::string Fmt(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
inline std::string Fmt(const char* fmt, ...) {
  char buf[512];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buf, sizeof(buf), fmt, args);
  va_end(args);
  return buf;
}

}  // namespace safecell::sim
