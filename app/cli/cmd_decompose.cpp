// metamorph-cli decompose PROJECT --out DIR: applies the project's decomposition edits and writes
// each mesh as OBJ with one group per component (source.obj, target.obj), to inspect or reuse.
#include <filesystem>

#include "app/cli/command.h"
#include "core/base/error.h"
#include "core/project/document.h"
#include "core/project/report.h"

namespace {

void write_side(const mm::MeshModel& model, const std::filesystem::path& path) {
  const auto& d = model.decomposition;
  std::vector<std::string> names;
  std::map<mm::ComponentId, int> group_of;
  for (const auto& c : d.components()) {
    group_of[c.id] = static_cast<int>(names.size());
    names.push_back(c.name);
  }
  std::vector<int> groups;
  for (auto id : d.face_labels()) groups.push_back(group_of[id]);
  mm::write_file_atomically(path, mm::obj_text(model.decomposition.mesh(), names, groups,
                                               "Components of " + model.loaded.display_name + " (metamorph-cli decompose)"));
}

void add_decompose_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("decompose", "Apply a project's decomposition edits and write source.obj and\n"
                                              "target.obj with one OBJ group per component.");
  auto project = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  cmd->add_option("project", *project, "The project (.mmproj)")->required();
  cmd->add_option("--out", *out, "Folder to write into (created if missing)")->required();
  cmd->callback([project, out] {
    const auto doc = mm::Document::open(*project);
    const std::filesystem::path dir(*out);
    std::error_code ec;
    std::filesystem::create_directories(dir, ec);
    if (ec) throw mm::Error(mm::cat(dir.string(), ": cannot create the folder (", ec.message(), ")"));
    write_side(doc.model(mm::Side::kSource), dir / "source.obj");
    write_side(doc.model(mm::Side::kTarget), dir / "target.obj");
    nlohmann::json report;
    report["source"] = mm::mesh_report(doc.model(mm::Side::kSource));
    report["target"] = mm::mesh_report(doc.model(mm::Side::kTarget));
    report["written"] = {(dir / "source.obj").string(), (dir / "target.obj").string()};
    mm::cli::emit(report.dump(2) + "\n");
  });
}

const mm::cli::Registration reg{"decompose", &add_decompose_command};

}  // namespace
