// metamorph-cli info MESH|PROJECT: what Metamorph sees in a mesh or a project (Foundation issue).
#include <filesystem>

#include "app/cli/command.h"
#include "core/base/error.h"
#include "core/project/document.h"
#include "core/project/report.h"

namespace {

void add_info_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("info", "Print what Metamorph sees in a mesh or a project, as JSON:\n"
                                         "vertices, triangles, genus, closedness, the repairs validation made,\n"
                                         "components and connections.");
  auto path = std::make_shared<std::string>();
  cmd->add_option("file", *path, "A mesh (.obj, .off, .ply, .stl) or a project (.mmproj)")->required();
  cmd->callback([path] {
    const std::filesystem::path file(*path);
    nlohmann::json out;
    if (file.extension() == ".mmproj") {
      const auto doc = mm::Document::open(file);
      out["project"] = file.filename().string();
      out["source"] = mm::mesh_report(doc.model(mm::Side::kSource));
      out["target"] = mm::mesh_report(doc.model(mm::Side::kTarget));
      out["constraints"] = doc.project().constraints.size();
      out["features"] = doc.project().features.size();
    } else {
      out = mm::mesh_report(mm::MeshModel::load(file));
    }
    mm::cli::emit(out.dump(2) + "\n");
  });
}

const mm::cli::Registration reg{"info", &add_info_command};

}  // namespace
