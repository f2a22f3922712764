#include "cli.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

extern char** environ;

namespace shapetrack::reliability {
namespace fs = std::filesystem;

std::string ProcessResult::Describe() const {
  return "exit " + std::to_string(exit_code) + " / signal " + std::to_string(signal) + "\n--- stdout:\n" + out +
         "--- stderr:\n" + err;
}

std::string ShapetrackBinary() { return SHAPETRACK_BIN; }

namespace {
pid_t Spawn(const std::vector<std::string>& args, const std::string& out_path, const std::string& err_path) {
  std::vector<std::string> argv_s;
  argv_s.push_back(ShapetrackBinary());
  argv_s.insert(argv_s.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_s) argv.push_back(a.data());
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 0, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&fa, 1, out_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_addopen(&fa, 2, err_path.c_str(), O_WRONLY | O_CREAT | (out_path == err_path ? O_APPEND : O_TRUNC), 0644);
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  if (rc != 0) throw std::runtime_error("posix_spawn " + argv_s[0] + ": " + std::strerror(rc));
  return pid;
}
}  // namespace

namespace {
ProcessResult FromStatus(int status) {
  ProcessResult r;
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  return r;
}
}  // namespace

ProcessResult Wait(pid_t pid) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error(std::string("waitpid: ") + std::strerror(errno));
  }
  return FromStatus(status);
}

bool Ended(pid_t pid, ProcessResult* result) {
  int status = 0;
  const pid_t r = waitpid(pid, &status, WNOHANG);
  if (r != pid) return false;
  *result = FromStatus(status);
  return true;
}

ProcessResult RunShapetrack(const std::vector<std::string>& args) {
  static int counter = 0;
  const fs::path tmp = fs::path(SHAPETRACK_BINARY_DIR) / "reliability-tmp";
  fs::create_directories(tmp);
  const std::string stem = (tmp / ("proc-" + std::to_string(::getpid()) + "-" + std::to_string(counter++))).string();
  const pid_t pid = Spawn(args, stem + ".out", stem + ".err");
  ProcessResult r = Wait(pid);
  r.out = ReadFile(stem + ".out");
  r.err = ReadFile(stem + ".err");
  fs::remove(stem + ".out");
  fs::remove(stem + ".err");
  return r;
}

pid_t SpawnShapetrack(const std::vector<std::string>& args, const std::string& log_path) {
  return Spawn(args, log_path, log_path);
}

std::string FreshDir(const std::string& name) {
  const fs::path dir = fs::path(SHAPETRACK_BINARY_DIR) / "reliability-tmp" / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

void WriteFile(const std::string& path, const std::string& contents) {
  std::ofstream f(path, std::ios::binary);
  f << contents;
  if (!f) throw std::runtime_error("cannot write " + path);
}

std::string ReadFile(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

std::map<std::string, uint64_t> HashTree(const std::string& dir) {
  std::map<std::string, uint64_t> out;
  if (!fs::exists(dir)) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    std::string bytes = ReadFile(e.path().string());
    for (std::size_t pos = 0; (pos = bytes.find(dir, pos)) != std::string::npos;) bytes.replace(pos, dir.size(), "@OUT@");
    uint64_t h = 14695981039346656037ull;
    for (unsigned char c : bytes) {
      h ^= c;
      h *= 1099511628211ull;
    }
    out[fs::relative(e.path(), dir).string()] = h;
  }
  return out;
}

std::string DiffTrees(const std::map<std::string, uint64_t>& a, const std::map<std::string, uint64_t>& b) {
  std::string d;
  for (const auto& [k, v] : a) {
    const auto it = b.find(k);
    if (it == b.end()) d += "only in first: " + k + "\n";
    else if (it->second != v) d += "differs: " + k + "\n";
  }
  for (const auto& [k, v] : b)
    if (!a.count(k)) d += "only in second: " + k + "\n";
  return d;
}

}  // namespace shapetrack::reliability
