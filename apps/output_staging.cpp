/// \file output_staging.cpp
/// OutputStaging: the staging folder, its commit manifest, and the recovery of dead runs.
#include "apps/output_staging.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "io/errors.hpp"

namespace strux::apps {
namespace {

namespace fs = std::filesystem;

constexpr const char* kStagingPrefix = ".strux-staging-";
constexpr const char* kManifest = ".commit";
constexpr const char* kLockFile = ".strux.lock";

/// What a commit does, in the order it does it: each name of `place` moves from the staging
/// folder into OUT; each name of `remove` leaves OUT.
struct Manifest {
  std::vector<std::string> place, remove;
};

bool EndsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

bool Exists(const fs::path& p) {
  std::error_code ec;
  return fs::exists(fs::symlink_status(p, ec));
}

bool IsRealDirectory(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(fs::symlink_status(p, ec));
}

/// The items a run wrote into `staging` (hidden bookkeeping and unfinished .partial files
/// excluded), sorted.
std::vector<std::string> StagedItems(const fs::path& staging) {
  std::vector<std::string> items;
  for (const fs::directory_entry& e : fs::directory_iterator(staging)) {
    const std::string name = e.path().filename().string();
    if (name.empty() || name[0] == '.' || EndsWith(name, ".partial")) continue;
    items.push_back(name);
  }
  std::sort(items.begin(), items.end());
  return items;
}

/// Writes the manifest under a temporary name and renames it: it exists whole or not at all.
void WriteManifest(const fs::path& staging, const Manifest& m) {
  const fs::path tmp = staging / (std::string(kManifest) + ".tmp");
  {
    std::ofstream out(tmp, std::ios::out | std::ios::trunc);
    for (const std::string& n : m.place) out << "place " << n << '\n';
    for (const std::string& n : m.remove) out << "remove " << n << '\n';
    out.close();
    if (!out) throw io::InputError(tmp.string(), "cannot write the commit manifest (disk full?)");
  }
  std::error_code ec;
  fs::rename(tmp, staging / kManifest, ec);
  if (ec) throw io::InputError(tmp.string(), "cannot rename the commit manifest: " + ec.message());
}

Manifest ReadManifest(const fs::path& path) {
  Manifest m;
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("place ", 0) == 0) m.place.push_back(line.substr(6));
    if (line.rfind("remove ", 0) == 0) m.remove.push_back(line.substr(7));
  }
  return m;
}

/// Moves OUT/NAME (a file, folder or link) out of the way, into the staging folder.
void MoveAside(const fs::path& out, const fs::path& staging, const std::string& name) {
  if (!Exists(out / name)) return;
  const fs::path aside = staging / (".old-" + name);
  std::error_code ec;
  fs::remove_all(aside, ec);
  fs::rename(out / name, aside, ec);
  if (ec)
    throw io::InputError((out / name).string(),
                         "cannot move the earlier output aside: " + ec.message());
}

/// Moves STAGING/NAME to OUT/NAME. A file replaces a file in one rename; a folder (or a change
/// of type) first moves the earlier one aside. Nothing to do when it was moved already.
void Place(const fs::path& out, const fs::path& staging, const std::string& name) {
  const fs::path from = staging / name, to = out / name;
  if (!Exists(from)) return;
  if (IsRealDirectory(from) || IsRealDirectory(to)) MoveAside(out, staging, name);
  std::error_code ec;
  fs::rename(from, to, ec);
  if (ec)
    throw io::InputError(to.string(), "cannot move the new output into place: " + ec.message());
}

/// Carries out `m` (again, if a run died half-way: every step is idempotent), then removes the
/// staging folder with the earlier outputs moved aside.
void Apply(const fs::path& out, const fs::path& staging, const Manifest& m) {
  for (const std::string& name : m.place) Place(out, staging, name);
  for (const std::string& name : m.remove) MoveAside(out, staging, name);
  std::error_code ec;
  fs::remove_all(staging, ec);
}

/// The staging folders of earlier runs into `out` died with their run (the caller holds the
/// lock): a committing one is finished, any other removed.
void RecoverDeadRuns(const fs::path& out) {
  std::vector<fs::path> stale;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(out, ec)) {
    if (e.path().filename().string().rfind(kStagingPrefix, 0) == 0) stale.push_back(e.path());
  }
  for (const fs::path& s : stale) {
    if (Exists(s / kManifest)) {
      Apply(out, s, ReadManifest(s / kManifest));
    } else {
      fs::remove_all(s, ec);
    }
  }
}

/// Opens and locks OUT/.strux.lock; the lock ends with the process, however it ends.
int LockOutputFolder(const fs::path& out) {
  const std::string path = (out / kLockFile).string();
  const int fd = ::open(path.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
  if (fd < 0)
    throw io::InputError(path, std::string("cannot create the lock file: ") + std::strerror(errno));
  if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd);
    throw io::InputError(out.string(),
                         "another strux run is writing into this folder (" + path +
                             " is locked); wait for it to end or choose another --out");
  }
  return fd;
}

std::string List(const std::vector<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "" : ", ") + n;
  return s;
}

}  // namespace

const std::vector<std::string> kPerFrameOutputs{
    "planes.jsonl", "detect_config.yaml", "components.jsonl", "masks", "pipeline_config.yaml",
    "overlay",      "contact.png"};
const std::vector<std::string> kMapOutputs{"scene_graph.json", "scene_graph.graphml", "map.ply",
                                           "viewer.html"};
const std::vector<std::string> kSlamOutputs{"trajectory.txt", "keyframes.txt", "tracking.txt"};

std::vector<std::string> AllOutputKinds(const std::vector<std::string>& a,
                                        const std::vector<std::string>& b,
                                        const std::vector<std::string>& c) {
  std::vector<std::string> all = a;
  all.insert(all.end(), b.begin(), b.end());
  all.insert(all.end(), c.begin(), c.end());
  return all;
}

std::string CommitReport::Describe() const {
  std::string s;
  if (!replaced.empty()) s += "; replaced the earlier " + List(replaced);
  if (!removed.empty())
    s += "; removed the earlier " + List(removed) + " (not written by this run)";
  return s;
}

OutputStaging::OutputStaging(const std::string& out_dir, std::vector<std::string> kinds)
    : out_dir_(out_dir), kinds_(std::move(kinds)) {
  if (out_dir_.empty()) throw std::runtime_error("--out: expected an output folder, got ''");
  std::error_code ec;
  fs::create_directories(out_dir_, ec);
  if (!fs::is_directory(out_dir_)) {
    throw io::InputError(out_dir_, "cannot create output folder" +
                                       (ec ? ": " + ec.message() : ": a file of that name exists"));
  }
  lock_fd_ = LockOutputFolder(out_dir_);
  RecoverDeadRuns(out_dir_);
  // NAME.partial beside the outputs: left by a killed run of a strux without staging.
  for (const std::string& kind : kinds_) fs::remove(fs::path(out_dir_) / (kind + ".partial"), ec);
  staging_dir_ = (fs::path(out_dir_) / (kStagingPrefix + std::to_string(::getpid()))).string();
  fs::create_directory(staging_dir_, ec);
  if (ec) throw io::InputError(staging_dir_, "cannot create the staging folder: " + ec.message());
}

OutputStaging::~OutputStaging() {
  if (!committed_ && !staging_dir_.empty()) {
    std::error_code ec;
    fs::remove_all(staging_dir_, ec);  // best effort: the next run removes what is left
  }
  if (lock_fd_ >= 0) ::close(lock_fd_);
}

std::string OutputStaging::Final(const std::string& staged) const {
  if (staged.compare(0, staging_dir_.size(), staging_dir_) != 0) return staged;
  const std::string rest = staged.substr(staging_dir_.size());
  if (rest.empty()) return out_dir_;
  if (rest[0] != '/') return staged;  // a sibling such as .strux-staging-12345x
  return (fs::path(out_dir_) / rest.substr(1)).string();
}

CommitReport OutputStaging::Commit() {
  if (committed_) throw std::logic_error("OutputStaging::Commit called twice");
  const fs::path out(out_dir_), staging(staging_dir_);
  Manifest m;
  m.place = StagedItems(staging);
  for (const std::string& kind : kinds_) {
    if (std::find(m.place.begin(), m.place.end(), kind) == m.place.end() && Exists(out / kind))
      m.remove.push_back(kind);
  }
  CommitReport report;
  const auto shown = [&](const std::string& name) {
    return IsRealDirectory(staging / name) || IsRealDirectory(out / name) ? name + "/" : name;
  };
  for (const std::string& n : m.place) {
    report.written.push_back(shown(n));
    if (Exists(out / n)) report.replaced.push_back(shown(n));
  }
  for (const std::string& n : m.remove) report.removed.push_back(shown(n));
  WriteManifest(staging, m);  // from here on the commit happens, even if this process dies
  committed_ = true;
  Apply(out, staging, m);
  return report;
}

}  // namespace strux::apps
