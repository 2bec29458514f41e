#pragma once
// printf-style formatting to a std::string, of any length (the text is
// measured first: nothing is cut), its format checked by the compiler.
// The one helper of control/ and sim/ for event details and messages.

#include <cstdarg>
#include <cstdio>
#include <string>

namespace safecell {

std::string Fmt(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
inline std::string Fmt(const char* fmt, ...) {
  va_list args, again;
  va_start(args, fmt);
  va_copy(again, args);
  const int n = std::vsnprintf(nullptr, 0, fmt, args);
  va_end(args);
  std::string out(n > 0 ? static_cast<size_t>(n) : 0, '\0');
  if (n > 0) std::vsnprintf(&out[0], out.size() + 1, fmt, again);
  va_end(again);
  return out;
}

}  // namespace safecell
