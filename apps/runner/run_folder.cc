#include "runner/run_folder.h"

#include <fcntl.h>
#include <stdio.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <system_error>

namespace safecell::runner {

namespace fs = std::filesystem;

StagedFile::StagedFile(const fs::path& dir, const std::string& name)
    : final_(dir / name), part_(dir / (name + ".part")) {
  out_.open(part_, std::ios::trunc);
  if (!out_) throw std::runtime_error("cannot write '" + part_.string() + "'; check that the output folder is writable");
}

StagedFile::~StagedFile() = default;

void StagedFile::Flush() {
  out_.flush();
  if (!out_) throw std::runtime_error("writing '" + part_.string() + "' failed (disk full?)");
}

void StagedFile::Commit() {
  out_.flush();
  const bool good = static_cast<bool>(out_);
  out_.close();
  if (!good || !out_) throw std::runtime_error("writing '" + part_.string() + "' failed (disk full?)");
  std::error_code ec;
  fs::rename(part_, final_, ec);
  if (ec) throw std::runtime_error("cannot rename '" + part_.string() + "' to '" + final_.string() + "': " + ec.message());
  committed_ = true;
}

bool RunFolder::MayReplace(const fs::path& dir, std::string* why) {
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(dir, ec);
  if (ec || !fs::exists(st)) return true;  // new
  if (!fs::is_directory(st)) {
    *why = "exists and is not a folder";
    return false;
  }
  if (fs::is_empty(dir, ec)) return true;
  if (fs::exists(dir / kMarker) || fs::exists(dir / "summary.json")) return true;
  *why = "exists, is not empty, and is not a safecell run's folder (no " + std::string(kMarker) + " or summary.json)";
  return false;
}

RunFolder::RunFolder(const fs::path& out) : out_(out) {
  if (out_.empty()) throw OutputFolderError("--out: needs a folder");
  // "out/" names the folder "out".
  if (!out_.has_filename()) out_ = out_.parent_path();
  std::string why;
  if (!MayReplace(out_, &why)) {
    throw OutputFolderError("--out '" + out_.string() + "' " + why +
                            "; choose a new folder, or remove this one if it is yours to replace");
  }
  const fs::path parent = out_.has_parent_path() ? out_.parent_path() : fs::path(".");
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) throw std::runtime_error("cannot create '" + parent.string() + "': " + ec.message());
  staging_ = parent / ("." + out_.filename().string() + ".partial-" + std::to_string(getpid()));
  fs::remove_all(staging_, ec);  // a leftover of a process with our pid
  fs::create_directory(staging_, ec);
  if (ec) throw std::runtime_error("cannot create '" + staging_.string() + "': " + ec.message());
}

RunFolder::~RunFolder() {
  if (committed_) return;
  std::error_code ec;
  fs::remove_all(staging_, ec);  // never throws from here
}

void RunFolder::Commit() {
  {
    StagedFile marker(staging_, kMarker);
    marker.out() << "a safecell run's outputs; the run is complete when summary.json is here\n";
    marker.Commit();
  }
  std::error_code ec;
  const bool existed = fs::exists(out_, ec);
  if (existed) {
    // Swap in one step: `out` is never missing, never half-written.
    if (renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, out_.c_str(), RENAME_EXCHANGE) != 0) {
      committed_ = true;  // keep the new outputs where they are
      throw std::runtime_error("cannot swap the new outputs '" + staging_.string() + "' in for '" + out_.string() +
                               "': " + std::strerror(errno) + " (the new outputs are complete in the former)");
    }
    committed_ = true;
    fs::remove_all(staging_, ec);  // now the earlier outputs
    if (ec) std::fprintf(stderr, "safecell: could not remove the earlier outputs in '%s': %s\n", staging_.c_str(),
                         ec.message().c_str());
    return;
  }
  fs::rename(staging_, out_, ec);
  if (ec) {
    committed_ = true;  // keep the new outputs where they are
    throw std::runtime_error("cannot rename '" + staging_.string() + "' to '" + out_.string() + "': " + ec.message() +
                             " (the new outputs are complete in the former)");
  }
  committed_ = true;
}

}  // namespace safecell::runner
