#pragma once
// Where a run's outputs go, so that earlier results survive until the new
// ones are whole.
//
// A run writes into a fresh folder beside --out (`.NAME.partial-PID`), each
// file as NAME.part renamed when complete, and the whole folder is swapped
// in for --out only at the end (renameat2 RENAME_EXCHANGE: one atomic step;
// the earlier outputs are then removed). A run that fails or throws leaves
// --out as it was; a killed run leaves its partial folder beside it, whose
// events.csv.part is readable (events are flushed as they happen).
//
// --out must be new, empty, or a previous run's folder (it holds the marker
// `.safecell-run`, or summary.json from before the marker): anything else
// is refused before the run starts, so a typo cannot swap away someone's
// folder.

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>

namespace safecell::runner {

// --out names something the run must not replace (exit 2).
class OutputFolderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A file written as NAME.part and renamed to NAME on Commit(); every write
// is checked there (a short write, e.g. a full disk, throws: exit 1).
class StagedFile {
 public:
  StagedFile(const std::filesystem::path& dir, const std::string& name);
  ~StagedFile();
  StagedFile(const StagedFile&) = delete;
  StagedFile& operator=(const StagedFile&) = delete;
  std::ofstream& out() { return out_; }
  // Flushes and checks the stream now (the events log, after each event).
  void Flush();
  void Commit();

 private:
  std::filesystem::path final_, part_;
  std::ofstream out_;
  bool committed_ = false;
};

class RunFolder {
 public:
  static constexpr const char* kMarker = ".safecell-run";

  // Checks `out` (throws OutputFolderError) and creates the partial folder beside it.
  explicit RunFolder(const std::filesystem::path& out);
  // Removes the partial folder unless Commit() ran.
  ~RunFolder();
  RunFolder(const RunFolder&) = delete;
  RunFolder& operator=(const RunFolder&) = delete;

  // Where the outputs are written until Commit().
  const std::filesystem::path& staging() const { return staging_; }
  const std::filesystem::path& out() const { return out_; }
  // Writes the marker and swaps the partial folder in for `out`; the
  // earlier outputs are removed after the swap.
  void Commit();

  // Leaves the partial folder in place (a run that failed on its way: its
  // *.part files are for a look; --out stays as it was).
  void KeepPartial() { committed_ = true; }

  // Whether `dir` may be replaced by a run: missing, empty, or a run's folder.
  static bool MayReplace(const std::filesystem::path& dir, std::string* why);

 private:
  std::filesystem::path out_, staging_;
  bool committed_ = false;
};

}  // namespace safecell::runner
