#include "shapetrack/eval/folder_kind.h"

#include <filesystem>

#include "shapetrack/io/files.h"
#include "shapetrack/io/run_folder.h"

namespace shapetrack::eval {

namespace fs = std::filesystem;

namespace {
std::string KindName(const std::string& kind) {
  if (kind == "mc") return "Monte-Carlo (mc)";
  if (kind == "sweep") return "sweep (mc --sweep)";
  return kind;
}
}  // namespace

std::string FolderKindOf(const std::string& dir) {
  const fs::path d(dir);
  std::error_code ec;
  if (fs::exists(d / kFolderKindFile, ec)) {
    const std::string path = (d / kFolderKindFile).string();
    std::string kind = io::ReadFile(path, 4096);
    while (!kind.empty() && (kind.back() == '\n' || kind.back() == '\r' || kind.back() == ' ')) kind.pop_back();
    if (kind != "run" && kind != "track" && kind != "simulate" && kind != "mc" && kind != "sweep")
      throw io::InputError(path, 1, "'" + kind + "' is not a folder kind (run, track, simulate, mc or sweep)");
    return kind;
  }
  if (fs::exists(d / "sweep.json", ec)) return "sweep";
  if (fs::exists(d / "mc.json", ec)) return "mc";
  if (fs::exists(d / "run.json", ec)) return io::ReadRunJson((d / "run.json").string()).recorded ? "track" : "run";
  if (fs::exists(d / "truth.csv", ec) || fs::exists(d / "scans.csv", ec)) return "simulate";
  return "";
}

void TakeFolderKind(const std::string& dir, const std::string& kind, const std::string& command) {
  const std::string found = FolderKindOf(dir);
  if (!found.empty() && found != kind)
    throw io::InputError(dir, 0,
                         "is a " + KindName(found) + " folder, and " + command + " writes a " + KindName(kind) +
                             " folder: give a new or empty folder (nothing was changed)");
  const fs::path record = fs::path(dir) / kFolderKindFile;
  std::error_code ec;
  if (!fs::exists(record, ec)) io::WriteFileAtomic(record.string(), kind + "\n");
}

}  // namespace shapetrack::eval
