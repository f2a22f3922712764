// shapetrack: simulate, track, evaluate and render. `shapetrack --help` lists the subcommands.
#include <cstdio>
#include <exception>
#include <map>
#include <string>

#include "command.h"
#include "shapetrack/eval/folder_lock.h"
#include "shapetrack/io/files.h"

namespace shapetrack::tools {
namespace {
std::map<std::string, CommandRegistrar>& Registry() {
  static std::map<std::string, CommandRegistrar> registry;
  return registry;
}
}  // namespace

int RegisterCommand(const char* name, CommandRegistrar registrar) {
  Registry()[name] = registrar;
  return 0;
}

}  // namespace shapetrack::tools

int main(int argc, char** argv) {
  using namespace shapetrack;
  CLI::App app{"shapetrack — simultaneous tracking and shape estimation with laser scanners"};
  app.require_subcommand(1);
  int exit_code = 0;
  for (const auto& [name, registrar] : tools::Registry()) registrar(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  } catch (const tools::BadInput& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const io::InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const eval::FolderInUse& e) {  // another writer holds the output folder
    std::fprintf(stderr, "%s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "shapetrack: error: %s\n", e.what());
    return 1;
  }
  return exit_code;
}
