// Issue 15, "One writer per output folder": eval::FolderLock between processes (fork), the
// takeover of a lock whose holder was SIGKILLed, and the message a second writer gets.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "shapetrack/eval/folder_lock.h"
#include "support/test_files.h"

namespace shapetrack::eval {
namespace {

using shapetrack::test::Slurp;
namespace fs = std::filesystem;

fs::path Fresh(const std::string& name) {
  const fs::path d = fs::path(SHAPETRACK_BINARY_DIR) / "test-output" / "folder-lock" / name;
  fs::remove_all(d);
  fs::create_directories(d.parent_path());
  return d;
}

// A child process that takes the lock of `dir`, reports on a pipe ('L' locked, 'E' error) and
// then waits to be killed.
pid_t ChildHolding(const fs::path& dir) {
  int fds[2];
  if (::pipe(fds) != 0) return -1;
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    try {
      FolderLock lock(dir.string(), "shapetrack test-child");
      (void)!::write(fds[1], "L", 1);
      for (;;) ::pause();
    } catch (...) {
      (void)!::write(fds[1], "E", 1);
    }
    ::_exit(3);
  }
  ::close(fds[1]);
  char c = 0;
  const bool ok = ::read(fds[0], &c, 1) == 1 && c == 'L';
  ::close(fds[0]);
  if (!ok && pid > 0) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, nullptr, 0);
    return -1;
  }
  return pid;
}

TEST(FolderLock, SecondProcessIsRefusedWithTheHolderThenTakesOverAfterSigkill) {
  const fs::path dir = Fresh("two-processes");
  const pid_t child = ChildHolding(dir);
  ASSERT_GT(child, 0) << "the child could not take the lock";
  const fs::path lock_file = dir / FolderLock::kFileName;
  ASSERT_TRUE(fs::exists(lock_file));
  EXPECT_NE(Slurp(lock_file).find("\"pid\":" + std::to_string(child)), std::string::npos) << Slurp(lock_file);

  std::optional<FolderInUse> refused;
  try {
    FolderLock second(dir.string(), "shapetrack test-parent");
  } catch (const FolderInUse& e) {
    refused = e;
  }
  ASSERT_TRUE(refused.has_value()) << "a second process got the lock of a held folder";
  EXPECT_EQ(refused->holder().pid, child);
  EXPECT_EQ(refused->holder().command, "shapetrack test-child");
  const std::string msg = refused->what();
  EXPECT_EQ(msg.rfind(dir.string() + ": is in use by pid " + std::to_string(child) + " on host ", 0), 0u) << msg;
  EXPECT_NE(msg.find(" since 20"), std::string::npos) << msg;
  EXPECT_NE(msg.find("(shapetrack test-child); wait for it or remove " + lock_file.string() +
                     " if that process is gone"),
            std::string::npos)
      << msg;
  EXPECT_THROW(RequireFolderNotLocked(dir.string()), FolderInUse);

  ASSERT_EQ(::kill(child, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status));
  ASSERT_TRUE(fs::exists(lock_file)) << "a SIGKILLed holder cannot remove its lock file";
  EXPECT_NO_THROW(RequireFolderNotLocked(dir.string())) << "a dead holder's lock still counts";
  {
    FolderLock taken(dir.string(), "shapetrack test-parent");
    ASSERT_TRUE(taken.taken_over().has_value());
    EXPECT_EQ(taken.taken_over()->pid, child);
    EXPECT_NE(Slurp(lock_file).find("\"pid\":" + std::to_string(::getpid())), std::string::npos);
    EXPECT_FALSE(taken.degraded());
  }
  EXPECT_FALSE(fs::exists(lock_file)) << "a released lock leaves no file";
  EXPECT_TRUE(fs::is_directory(dir)) << "the folder existed before this lock: it stays";
}

TEST(FolderLock, ReleasedLockCanBeTakenByAnotherProcess) {
  const fs::path dir = Fresh("release");
  { FolderLock first(dir.string(), "shapetrack test"); }
  const pid_t child = ChildHolding(dir);
  ASSERT_GT(child, 0) << "the lock was not released";
  ::kill(child, SIGKILL);
  ::waitpid(child, nullptr, 0);
}

TEST(FolderLock, SecondLockInTheSameProcessIsRefused) {
  const fs::path dir = Fresh("same-process");
  FolderLock first(dir.string(), "shapetrack first");
  try {
    FolderLock second((dir / "." ).string(), "shapetrack second");
    FAIL() << "two locks of one folder in one process";
  } catch (const FolderInUse& e) {
    EXPECT_EQ(e.holder().pid, ::getpid());
    EXPECT_EQ(e.holder().command, "shapetrack first");
  }
  // The refused attempt must not have dropped the first lock (closing a descriptor of the
  // file would release the process's fcntl lock). Asked from another process, which does not
  // share this one's table of held folders: exit 0 = the lock is still held by this process.
  const pid_t child = ::fork();
  if (child == 0) {
    const int fd = ::open((dir / FolderLock::kFileName).c_str(), O_RDONLY);
    struct flock fl {};
    fl.l_type = F_WRLCK;
    fl.l_whence = SEEK_SET;
    if (fd < 0 || ::fcntl(fd, F_GETLK, &fl) != 0) ::_exit(2);
    ::_exit(fl.l_type != F_UNLCK && fl.l_pid == ::getppid() ? 0 : 1);
  }
  ASSERT_GT(child, 0);
  int status = -1;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "the refused second lock released the first one";
}

TEST(FolderLock, FolderCreatedForTheLockIsRemovedIfNothingWasWritten) {
  const fs::path dir = Fresh("created") / "out";
  { FolderLock lock(dir.string(), "shapetrack test"); EXPECT_TRUE(fs::is_directory(dir)); }
  EXPECT_FALSE(fs::exists(dir));
  {
    FolderLock lock(dir.string(), "shapetrack test");
    std::ofstream(dir / "scans.csv") << "x\n";
  }
  EXPECT_TRUE(fs::exists(dir / "scans.csv"));
  EXPECT_FALSE(fs::exists(dir / FolderLock::kFileName));
}

TEST(FolderLock, GarbageLockFileWithoutHolderIsTakenOver) {
  const fs::path dir = Fresh("garbage");
  fs::create_directories(dir);
  std::ofstream(dir / FolderLock::kFileName) << "not json";
  FolderLock lock(dir.string(), "shapetrack test");
  EXPECT_FALSE(lock.taken_over().has_value());
  EXPECT_NE(Slurp(dir / FolderLock::kFileName).find("\"command\":\"shapetrack test\""), std::string::npos);
}

// Four processes take and release one folder's lock as fast as they can, so the lock file is
// created, locked and unlinked under each other's feet: never two holders at once (a marker
// created with O_EXCL while holding proves it) and no error but FolderInUse. (The window of the
// unlink-before-unlock race that the inode check closes is too narrow for this test to hit it
// reliably; it guards mutual exclusion as a whole.)
TEST(FolderLock, RacingProcessesNeverHoldTheLockTogether) {
  const fs::path dir = Fresh("race");
  fs::create_directories(dir);
  const std::string marker = (dir.parent_path() / "race-held").string();
  ::unlink(marker.c_str());
  std::vector<pid_t> children;
  for (int c = 0; c < 4; ++c) {
    const pid_t pid = ::fork();
    if (pid == 0) {
      int held = 0;
      for (int i = 0; i < 300; ++i) {
        try {
          FolderLock lock(dir.string(), "shapetrack race");
          const int fd = ::open(marker.c_str(), O_CREAT | O_EXCL | O_WRONLY, 0644);
          if (fd < 0) ::_exit(1);  // somebody else holds the lock too
          ::close(fd);
          ++held;
          ::unlink(marker.c_str());
        } catch (const FolderInUse&) {
        } catch (...) {
          ::_exit(2);
        }
      }
      ::_exit(held > 0 ? 0 : 3);
    }
    ASSERT_GT(pid, 0);
    children.push_back(pid);
  }
  for (const pid_t pid : children) {
    int status = -1;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_NE(WEXITSTATUS(status), 1) << "two processes held the lock at once";
    EXPECT_NE(WEXITSTATUS(status), 2) << "an error other than FolderInUse";
  }
  EXPECT_FALSE(fs::exists(dir / FolderLock::kFileName));
}

TEST(FolderLock, HolderDescriptionLeavesOutUnknownParts) {
  EXPECT_EQ(LockHolder{}.Describe(), "an unknown process");
  LockHolder h;
  h.pid = 1234;
  h.host = "h";
  h.started = "2026-12-16T10:15:02Z";
  h.command = "shapetrack mc";
  EXPECT_EQ(FolderInUse("OUT", h).what(),
            std::string("OUT: is in use by pid 1234 on host h since 2026-12-16T10:15:02Z (shapetrack mc); wait "
                        "for it or remove OUT/.shapetrack.lock if that process is gone"));
}

}  // namespace
}  // namespace shapetrack::eval
