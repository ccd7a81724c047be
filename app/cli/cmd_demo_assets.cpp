// metamorph-cli demo-assets [--out DIR] [--from DIR]: regenerates the procedural demo meshes
// assets/T.obj and assets/U.obj (thesis Fig 4.20, 4.23, 6.8) from core/mesh/shapes.cpp and, with
// --from, copies the third-party meshes of the cow-triceratops demo (cow.obj, triceratops.obj) from
// that folder after checking their SHA-256 (core/project/demo_meshes.h; issue 22).
#include <filesystem>
#include <fstream>

#include "app/cli/command.h"
#include "core/base/error.h"
#include "core/mesh/shapes.h"
#include "core/project/demo_meshes.h"
#include "core/project/project.h"

namespace {

void add_demo_assets_command(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "demo-assets",
      "Write the generated demo meshes T.obj and U.obj into a folder; with --from, also copy the cow-triceratops "
      "demo's cow.obj and triceratops.obj from a folder that holds them (checked by SHA-256).");
  auto out = std::make_shared<std::string>("assets");
  auto from = std::make_shared<std::string>();
  cmd->add_option("--out", *out, "Folder to write into (created if missing)")->capture_default_str();
  cmd->add_option("--from", *from,
                  "Folder holding cow.obj and triceratops.obj (in a checkout: ../shared/assets); public sources in "
                  "assets/README.md");
  cmd->callback([out, from] {
    const std::filesystem::path dir(*out);
    std::vector<std::filesystem::path> copied;
    if (!from->empty()) copied = mm::copy_demo_meshes(*from, dir);  // checks everything before writing
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw mm::Error(mm::cat(dir.string(), ": cannot create the folder (", ec.message(), ")"));
    mm::write_file_atomically(dir / "T.obj", mm::t_shape_obj());
    mm::write_file_atomically(dir / "U.obj", mm::u_shape_obj());
    nlohmann::json written = {(dir / "T.obj").string(), (dir / "U.obj").string()};
    for (const auto& p : copied) written.push_back(p.string());
    mm::cli::emit(nlohmann::json({{"written", written}}).dump(2) + "\n");
  });
}

const mm::cli::Registration reg{"demo-assets", &add_demo_assets_command};

}  // namespace
