// metamorph-cli align PROJECT [--out FILE] [--surfaces-only]: the automatic alignment of the target
// mesh onto the source (issue 18, item 1; core/align/align.h), printed as JSON; with --out, the
// project with the target placed so (MeshSpec::placement) is written there (it may be PROJECT
// itself). Three or more feature-vertex pairs decide the turn unless --surfaces-only.
#include <filesystem>

#include "app/cli/command.h"
#include "core/align/align.h"
#include "core/base/error.h"
#include "core/project/commands.h"
#include "core/project/document.h"

namespace {

void add_align_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("align", "Align the target mesh onto the source: a rotation, uniform scale and\n"
                                          "translation from principal axes and ICP, chosen by the symmetric distance\n"
                                          "(or fitted to three or more feature-vertex pairs). Prints it as JSON;\n"
                                          "--out writes the project with the target placed so.");
  auto project = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto surfaces_only = std::make_shared<bool>(false);
  cmd->add_option("project", *project, "The project (.mmproj)")->required();
  cmd->add_option("--out", *out, "Write the aligned project here (may be the project itself)");
  cmd->add_flag("--surfaces-only", *surfaces_only,
                "Align by the surfaces alone; by default three or more feature-vertex pairs decide");
  cmd->callback([project, out, surfaces_only] {
    auto doc = mm::Document::open(*project);
    const auto& source = doc.model(mm::Side::kSource);
    const auto& target = doc.model(mm::Side::kTarget);
    const mm::Alignment a = mm::align_meshes(*source.loaded.mesh, *target.loaded.mesh, target.placement, {},
                                             *surfaces_only ? std::vector<mm::Landmark>{} : mm::vertex_landmarks(doc));
    nlohmann::ordered_json j;
    j["placement"] = mm::placement_to_json(a.placement);
    j["rotation_degrees"] = a.rotation_degrees;
    // Mean distances between the surfaces, as fractions of the source's bounding-box diagonal.
    j["distance"] = {{"files", a.distance_before}, {"current", a.distance_now}, {"aligned", a.distance_after}};
    j["starts"] = a.starts;
    j["landmarks"] = a.landmarks;  // feature-vertex pairs fitted (0: by the surfaces)
    if (!out->empty()) {
      doc.execute(std::make_unique<mm::SetPlacementCommand>(mm::Side::kTarget, a.placement, "Align"));
      doc.save_as(*out);
      j["written"] = std::filesystem::absolute(*out).lexically_normal().string();
    }
    mm::cli::emit(j.dump(2) + "\n");
  });
}

const mm::cli::Registration reg{"align", &add_align_command};

}  // namespace
