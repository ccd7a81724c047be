// Helpers shared by the test suites: paths to assets and test data, file reading, running the CLI.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "tests/demo_meshes.h"

namespace mm::test {

inline std::filesystem::path source_dir() { return MM_SOURCE_DIR; }
inline std::filesystem::path asset(const std::string& name) { return source_dir() / "assets" / name; }
inline std::filesystem::path data(const std::string& name) { return source_dir() / "tests" / "data" / name; }
inline std::filesystem::path shared_asset(const std::string& name) {
  return source_dir().parent_path() / "shared" / "assets" / name;
}

inline std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// A fresh empty folder under the build tree, unique per test.
inline std::filesystem::path scratch_dir(const std::string& name) {
  auto dir = std::filesystem::path(MM_BINARY_DIR) / "test-scratch" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

struct RunResult {
  int exit_code = -1;
  std::string out, err;
};

// Runs a command line through the shell, capturing stdout and stderr.
inline RunResult run(const std::string& command) {
  static int counter = 0;
  const auto dir = std::filesystem::path(MM_BINARY_DIR) / "test-scratch";
  std::filesystem::create_directories(dir);
  const auto base = dir / ("run-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
  const std::string out = base.string() + ".out", err = base.string() + ".err";
  const int status = std::system((command + " >" + out + " 2>" + err).c_str());
  RunResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_text(out);
  r.err = read_text(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

inline std::string cli() { return std::string(MM_BINARY_DIR) + "/app/metamorph-cli"; }
// A path as one shell word (the test paths hold no quote).
inline std::string quoted(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

}  // namespace mm::test
