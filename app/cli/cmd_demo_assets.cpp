// metamorph-cli demo-assets --out DIR: regenerates the procedural demo meshes assets/T.obj and
// assets/U.obj (thesis Fig 4.20, 4.23, 6.8) from core/mesh/shapes.cpp.
#include <filesystem>
#include <fstream>

#include "app/cli/command.h"
#include "core/base/error.h"
#include "core/mesh/shapes.h"
#include "core/project/project.h"

namespace {

void add_demo_assets_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("demo-assets", "Write the generated demo meshes T.obj and U.obj into a folder.");
  auto out = std::make_shared<std::string>("assets");
  cmd->add_option("--out", *out, "Folder to write into (created if missing)")->capture_default_str();
  cmd->callback([out] {
    const std::filesystem::path dir(*out);
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw mm::Error(mm::cat(dir.string(), ": cannot create the folder (", ec.message(), ")"));
    mm::write_file_atomically(dir / "T.obj", mm::t_shape_obj());
    mm::write_file_atomically(dir / "U.obj", mm::u_shape_obj());
    mm::cli::emit(nlohmann::json({{"written", {(dir / "T.obj").string(), (dir / "U.obj").string()}}}).dump(2) + "\n");
  });
}

const mm::cli::Registration reg{"demo-assets", &add_demo_assets_command};

}  // namespace
