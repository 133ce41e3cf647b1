#pragma once
/// \file output_staging.hpp
/// All-or-nothing outputs of a run. Every writer of a run writes into the staging folder
/// OUT/.strux-staging-<pid>/ (OutputStaging::dir()), and Commit() moves the written items (files
/// and folders such as masks/) into OUT at the end, each over its old version, and removes the
/// earlier outputs of the kinds the command writes that this run did not write (they would look
/// current). A run that fails or is interrupted removes its staging folder (the destructor), so
/// OUT keeps the earlier results unmixed; a killed run (SIGKILL) leaves a staging folder, never
/// a half-written file under a final name, and the next run into OUT cleans it up. Commit first
/// writes a manifest (.commit) into the staging folder; a run killed during the moves is thus
/// finished (rolled forward) by the next run instead of leaving old and new outputs mixed.
/// OUT/.strux.lock (flock) keeps two runs from writing into one folder. Apps-internal.

#include <string>
#include <vector>

namespace strux::apps {

/// The per-frame outputs of `strux detect` (with and without --segmenter), `map` and `slam`.
extern const std::vector<std::string> kPerFrameOutputs;
/// The map exports of `strux map` and `strux slam`.
extern const std::vector<std::string> kMapOutputs;
/// The trajectory files of `strux slam`.
extern const std::vector<std::string> kSlamOutputs;

/// The output kinds of a command: the concatenation of `a`, `b` and `c`.
std::vector<std::string> AllOutputKinds(const std::vector<std::string>& a,
                                        const std::vector<std::string>& b,
                                        const std::vector<std::string>& c = {});

/// What a Commit did to OUT.
struct CommitReport {
  std::vector<std::string> written;   ///< Items placed (folders end in '/').
  std::vector<std::string> replaced;  ///< Of those, the ones that replaced an earlier output.
  std::vector<std::string> removed;   ///< Earlier outputs of other kinds, removed.

  /// For a summary line: "" when OUT held no earlier output, else e.g. "; replaced the earlier
  /// planes.jsonl, masks/; removed the earlier components.jsonl (not written by this run)".
  std::string Describe() const;
};

/// The staging folder of one run. Not copyable; one per run and output folder.
class OutputStaging {
 public:
  /// Creates `out_dir` if needed, locks it (OUT/.strux.lock), finishes or removes the staging
  /// folders of earlier runs that died, removes their stale NAME.partial files of `kinds`, and
  /// creates the staging folder. `kinds`: the output names (files, or folders without a
  /// trailing '/') this command writes; Commit removes those of them this run did not write.
  /// Throws std::runtime_error naming --out for an empty path, io::InputError naming the folder
  /// when it cannot be created or another strux run is writing into it.
  OutputStaging(const std::string& out_dir, std::vector<std::string> kinds);
  /// Uncommitted: removes the staging folder and everything in it (never throws).
  ~OutputStaging();
  OutputStaging(const OutputStaging&) = delete;
  OutputStaging& operator=(const OutputStaging&) = delete;

  /// The staging folder: the output folder to give every writer of the run.
  const std::string& dir() const { return staging_dir_; }
  /// The final output folder.
  const std::string& out_dir() const { return out_dir_; }
  /// The path `staged` (in dir()) will have after Commit; other paths unchanged.
  std::string Final(const std::string& staged) const;

  /// Moves every item of the staging folder into OUT (replacing), removes the earlier outputs of
  /// `kinds` that this run did not write, and removes the staging folder. Leftover NAME.partial
  /// files of an unfinished writer are not published. Throws io::InputError naming the item
  /// when a move fails (a later run then finishes the commit).
  CommitReport Commit();

 private:
  std::string out_dir_;
  std::string staging_dir_;
  std::vector<std::string> kinds_;
  int lock_fd_ = -1;
  bool committed_ = false;
};

}  // namespace strux::apps
