#pragma once
/// The files of one run committed as one set: all are written to temporaries first, then renamed,
/// each meta.json last, so that a failed write leaves every earlier file of the run as it was.
#include <filesystem>
#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace saunter {

/// While an OutputSet is open on a thread, AtomicFile::commit() there only finishes its temporary
/// and hands it to the set. commit() then writes the set's record into every staged meta.json
/// ("output_set": each file of the set with its FNV-1a 64 checksum) and renames the data files,
/// then the meta.json files. A set destroyed without commit() removes its temporaries. Sets nest:
/// an inner one joins the outer (its files are renamed when the outer commits).
class OutputSet {
 public:
  OutputSet();
  ~OutputSet();
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  /// Renames every staged file into place; throws IoError naming the file that could not be.
  void commit();

  /// Runs `action` once the set open on this thread has renamed its files (at once if none is
  /// open): a checkpoint is removed only when the results that replace it are in place.
  static void after_commit(std::function<void()> action);

  /// The set open on this thread that files join (the outermost), or null.
  static OutputSet* current();
  /// Takes the finished temporary `tmp` of `target` (a later one for the same target replaces it).
  void stage(const std::filesystem::path& target, const std::filesystem::path& tmp);

 private:
  std::vector<std::pair<std::filesystem::path, std::filesystem::path>> staged_;  // target, temporary
  std::vector<std::function<void()>> after_;
  OutputSet* outer_ = nullptr;
  bool committed_ = false;
};

/// For a meta.json with an "output_set" record: "" if every file it names is beside it with its
/// checksum, else what differs ("steps.csv was changed or belongs to another run"). A meta.json
/// without a record gives "".
std::string check_output_set(const std::filesystem::path& meta);

}  // namespace saunter
