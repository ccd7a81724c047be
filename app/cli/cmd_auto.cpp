// metamorph-cli auto SOURCE TARGET --out PROJECT [--no-align]: from two plain meshes to a project
// that morphs (issue 18, item 4): the target aligned onto the source (core/align/align.h), both cut
// into parts by their skeletons, the parts paired by kind and place, the paired limbs' tips made
// feature pairs (core/project/auto_prepare.h). Writes the project (meshes referenced relative to it)
// and prints a JSON summary of what it made.
#include <filesystem>

#include "app/cli/command.h"
#include "core/align/align.h"
#include "core/base/error.h"
#include "core/project/auto_prepare.h"
#include "core/project/commands.h"
#include "core/project/document.h"

namespace {

nlohmann::ordered_json parts_json(const mm::AutoParts& parts) {
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const auto& p : parts.parts)
    list.push_back({{"name", p.name}, {"kind", mm::part_kind_name(p.kind)}, {"area", p.area}});
  return list;
}

void add_auto_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("auto", "Make a project from two plain meshes: align the target onto the source,\n"
                                         "cut both into parts by their skeletons (body, legs, neck, head, tail, horns, ears),\n"
                                         "pair the parts by kind and place and pair the tips of paired limbs.\n"
                                         "Writes the project and prints a JSON summary.");
  auto source = std::make_shared<std::string>();
  auto target = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  auto no_align = std::make_shared<bool>(false);
  cmd->add_option("source", *source, "The source mesh (OBJ, OFF, PLY or STL)")->required();
  cmd->add_option("target", *target, "The target mesh (OBJ, OFF, PLY or STL)")->required();
  cmd->add_option("--out", *out, "The project to write (.mmproj); meshes are referenced relative to it")->required();
  cmd->add_flag("--no-align", *no_align, "Keep the target where its file has it");
  cmd->callback([source, target, out, no_align] {
    const std::filesystem::path file(*out);
    if (file.extension() != ".mmproj")
      throw mm::Error(mm::cat("--out ", *out, ": a project file must end in .mmproj"));
    auto doc = mm::Document::from_meshes(*source, *target);
    nlohmann::ordered_json j;
    if (!*no_align) {
      const auto& s = doc.model(mm::Side::kSource);
      const auto& t = doc.model(mm::Side::kTarget);
      const mm::Alignment a = mm::align_meshes(*s.loaded.mesh, *t.loaded.mesh, t.placement);
      doc.execute(std::make_unique<mm::SetPlacementCommand>(mm::Side::kTarget, a.placement, "Align"));
      j["placement"] = mm::placement_to_json(a.placement);
      j["rotation_degrees"] = a.rotation_degrees;
    }
    auto command = std::make_unique<mm::AutoPrepareCommand>();
    auto* prepare = command.get();
    const auto notes = doc.execute(std::move(command));
    const mm::AutoPrepared& p = prepare->prepared();
    j["source"] = {{"parts", parts_json(p.parts[0])}, {"skeleton_points", p.parts[0].skeleton_points}};
    j["target"] = {{"parts", parts_json(p.parts[1])}, {"skeleton_points", p.parts[1].skeleton_points}};
    nlohmann::ordered_json pairs = nlohmann::ordered_json::array();
    for (const auto& c : doc.project().constraints) pairs.push_back({{"source", c.source}, {"target", c.target}});
    j["pairs"] = pairs;
    j["feature_pairs"] = doc.project().features.size();
    j["notes"] = notes;
    doc.save_as(file);
    j["written"] = std::filesystem::absolute(file).lexically_normal().string();
    mm::cli::emit(j.dump(2) + "\n");
  });
}

const mm::cli::Registration reg{"auto", &add_auto_command};

}  // namespace
