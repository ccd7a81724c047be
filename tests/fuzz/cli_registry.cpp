// The subcommand registry of metamorph-cli (app/cli/command.h) for running a subcommand in process:
// the fuzz targets link app/cli/cmd_global.cpp without app/cli/main.cpp, whose definitions these
// mirror, and clear the collected output between inputs.
#include "app/cli/command.h"

namespace mm::cli {

std::vector<std::pair<std::string, AddCommand>>& registry() {
  static std::vector<std::pair<std::string, AddCommand>> commands;
  return commands;
}

Registration::Registration(std::string name, AddCommand add) { registry().emplace_back(std::move(name), std::move(add)); }

namespace {
std::string& pending_output() {
  static std::string out;
  return out;
}
}  // namespace

void emit(const std::string& text) { pending_output() += text; }
const std::string& emitted() { return pending_output(); }
void clear_emitted_for_tests() { pending_output().clear(); }

}  // namespace mm::cli
