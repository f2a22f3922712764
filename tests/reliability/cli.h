// Helpers for the reliability tests that drive the real `shapetrack` binary: run it with
// arguments, capture stdout/stderr and the exit status, hash output folders.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace shapetrack::reliability {

struct ProcessResult {
  int exit_code = -1;  ///< exit status, or -1 if killed by a signal
  int signal = 0;      ///< terminating signal, 0 if it exited
  std::string out;     ///< stdout
  std::string err;     ///< stderr
  /// For failure messages: "exit 2 / signal 0\nstdout...\nstderr...".
  std::string Describe() const;
};

/// Path of the shapetrack binary under test (compile definition SHAPETRACK_BIN).
std::string ShapetrackBinary();

/// Runs `shapetrack args...` to completion (stdin /dev/null).
ProcessResult RunShapetrack(const std::vector<std::string>& args);

/// Starts `shapetrack args...` in the background; stdout/stderr go to `log_path`.
pid_t SpawnShapetrack(const std::vector<std::string>& args, const std::string& log_path);
/// Waits for a spawned process; returns its ProcessResult (out/err empty).
ProcessResult Wait(pid_t pid);
/// True (and *result set) if the spawned process has ended; does not block.
bool Ended(pid_t pid, ProcessResult* result);

/// A fresh, empty folder under the build tree (removed at the start, kept after the test for
/// inspection).
std::string FreshDir(const std::string& name);
void WriteFile(const std::string& path, const std::string& contents);
std::string ReadFile(const std::string& path);

/// FNV-1a 64 of every regular file under `dir`, keyed by relative path (sorted). Occurrences
/// of the folder's own path in a file (reports print where they are) are hashed as "@OUT@", so
/// two folders compare by content, not by where they were written.
std::map<std::string, uint64_t> HashTree(const std::string& dir);
/// Human-readable list of the files whose hashes differ (or exist in only one tree).
std::string DiffTrees(const std::map<std::string, uint64_t>& a, const std::map<std::string, uint64_t>& b);

}  // namespace shapetrack::reliability
