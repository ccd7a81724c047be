// Subcommand registry of metamorph-cli. A subcommand file defines
//   static const mm::cli::Registration reg{"name", &add_name_command};
// and its add function attaches a CLI11 subcommand whose callback does the work. Errors are thrown
// as mm::Error; main prints them on stderr and exits 1 (stdout stays empty).
#pragma once

#include <CLI/CLI.hpp>

#include <functional>
#include <string>
#include <vector>

namespace mm::cli {

using AddCommand = std::function<void(CLI::App&)>;

struct Registration {
  Registration(std::string name, AddCommand add);
};

// The registered subcommands, sorted by name so that --help lists them in a stable order.
std::vector<std::pair<std::string, AddCommand>>& registry();

// Writes `text` to stdout only after the whole command succeeded; a command that fails half way
// therefore prints nothing on stdout.
void emit(const std::string& text);

// What emit() collected; main prints it once the command returned without error.
const std::string& emitted();

}  // namespace mm::cli
