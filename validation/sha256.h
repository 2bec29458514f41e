#pragma once
// SHA-256 (OpenSSL libcrypto), to check a run folder's scenario.resolved.yaml against the
// scenario_sha256 its summary records.

#include <string>

namespace safecell::validation {

// The digest of `bytes` as 64 lower-case hex digits.
std::string Sha256Hex(const std::string& bytes);

}  // namespace safecell::validation
