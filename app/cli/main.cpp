#include <algorithm>
#include <cstdio>
#include <iostream>

#include "app/cli/command.h"
#include "app/common/large_pages.h"
#include "core/base/error.h"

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

}  // namespace mm::cli

int main(int argc, char** argv) {
  mm::app::use_large_pages(argv);
  CLI::App app{"metamorph-cli: component-based mesh morphing from the command line.\n"
               "Every subcommand has --help. Output is JSON on stdout; errors go to stderr with exit code 1."};
  app.require_subcommand(1);
  auto& commands = mm::cli::registry();
  std::sort(commands.begin(), commands.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  for (auto& [name, add] : commands) add(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const mm::Error& e) {
    std::cerr << "metamorph-cli: error: " << e.what() << "\n";
    return 1;
  } catch (const mm::InternalError& e) {
    std::cerr << "metamorph-cli: " << e.what() << "\nPlease report this with the input that caused it.\n";
    return 1;
  } catch (const std::bad_alloc&) {
    std::cerr << "metamorph-cli: error: out of memory; the input is too large for this machine.\n";
    return 1;
  } catch (const std::exception& e) {
    std::cerr << "metamorph-cli: error: " << e.what() << "\n";
    return 1;
  }
  std::fputs(mm::cli::emitted().c_str(), stdout);
  return 0;
}
