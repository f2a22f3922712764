// One writer per output folder (issue 15, docs/reliability.md "One writer per output folder").
//
// `mc`, `run`, `simulate` and `track` hold a FolderLock on their output folder for their whole
// run: an exclusive fcntl(F_SETLK) write lock on OUT/.shapetrack.lock, which records the holder
// (pid, host, start time, command) as JSON for the message a second writer gets. The kernel (or,
// on NFS, the server's lock manager) releases the lock when the holder dies, so a lock file left
// by a SIGKILLed process is simply taken over. On a file system without working fcntl locks
// (ENOLCK, e.g. NFSv3 without lockd) the lock degrades to the record: a holder on this host is
// alive iff its pid exists; a holder on another host is assumed alive.
#pragma once

#include <optional>
#include <stdexcept>
#include <string>

namespace shapetrack::eval {

/// Who holds (or held) a folder lock: the JSON record inside the lock file.
struct LockHolder {
  long pid = 0;          ///< 0: unknown
  std::string host;      ///< gethostname(); "" unknown
  std::string started;   ///< UTC, e.g. 2026-12-16T10:15:02Z; "" unknown
  std::string command;   ///< e.g. "shapetrack mc"; "" unknown
  /// "pid 1234 on host h since 2026-12-16T10:15:02Z (shapetrack mc)", leaving out unknown parts.
  std::string Describe() const;
};

/// A live process (another one, or this one) holds the folder's lock. The CLI exits with 1.
class FolderInUse : public std::runtime_error {
 public:
  FolderInUse(const std::string& folder, const LockHolder& holder);
  const LockHolder& holder() const { return holder_; }

 private:
  LockHolder holder_;
};

/// RAII exclusive lock on an output folder. Not copyable or movable; at most one per folder
/// in a process (a second one throws FolderInUse naming this process).
class FolderLock {
 public:
  static constexpr const char* kFileName = ".shapetrack.lock";

  /// Creates `folder` if it does not exist and takes its lock for `command` (e.g.
  /// "shapetrack mc"). Throws FolderInUse if a live process holds it, std::runtime_error if
  /// the lock file cannot be created or locked.
  FolderLock(const std::string& folder, const std::string& command);
  /// Removes the lock file and releases the lock; removes the folder again if this lock
  /// created it and nothing else was written there.
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

  /// The record of a holder that died with the lock (its file was left behind), if any.
  const std::optional<LockHolder>& taken_over() const { return taken_over_; }
  /// True if the file system refused fcntl locks and only the pid/host record protects the
  /// folder.
  bool degraded() const { return degraded_; }
  const std::string& path() const { return path_; }

 private:
  std::string folder_, path_, key_;
  int fd_ = -1;
  bool created_folder_ = false;
  bool degraded_ = false;
  std::optional<LockHolder> taken_over_;
};

/// For readers that must not see a folder being written (mc-merge's shard folders): throws
/// FolderInUse if a live process holds `folder`'s lock. Creates nothing.
void RequireFolderNotLocked(const std::string& folder);

/// This process's record as it would be written now (for tests and messages).
LockHolder CurrentProcessHolder(const std::string& command);

}  // namespace shapetrack::eval
