// The one place the commands that write an output folder (mc, mc-merge, run, simulate, track)
// take its lock (docs/reliability.md, "One writer per output folder"). Hold the returned lock
// for the whole command; a second writer gets eval::FolderInUse, which main() turns into exit 1.
#pragma once

#include <cstdio>
#include <memory>
#include <string>

#include "shapetrack/eval/folder_lock.h"

namespace shapetrack::tools {

inline std::unique_ptr<eval::FolderLock> LockOutputFolder(const std::string& dir, const std::string& command) {
  auto lock = std::make_unique<eval::FolderLock>(dir, "shapetrack " + command);
  if (lock->taken_over())
    std::fprintf(stderr, "%s: %s: took over the lock left by %s, which is no longer running\n", command.c_str(),
                 dir.c_str(), lock->taken_over()->Describe().c_str());
  if (lock->degraded())
    std::fprintf(stderr,
                 "%s: %s: the file system refuses fcntl locks; only the pid/host record in %s guards the "
                 "folder\n",
                 command.c_str(), dir.c_str(), lock->path().c_str());
  return lock;
}

}  // namespace shapetrack::tools
