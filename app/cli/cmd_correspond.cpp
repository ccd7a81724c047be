// metamorph-cli correspond PROJECT.mmproj: the correspondence a project deduces, as JSON — the
// global level (constraints, leaves, the complete correspondence; the format of `metamorph-cli
// global`) and the local level ("local": per component pair the user, implied and assumed feature
// pairs, the potential features, counts by origin; format in core/local/report.h).
#include "app/cli/command.h"
#include "core/base/error.h"
#include "core/global/report.h"
#include "core/local/layout_input.h"
#include "core/local/report.h"
#include "core/patches/report.h"
#include "core/project/pipeline.h"

namespace {

void add_correspond_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("correspond", "Print the correspondence a project deduces: the constraints, the\n"
                                               "constraint tree's leaves, the complete correspondence (G_st) and the\n"
                                               "local feature pairs and the compatible patch layouts of every component pair.");
  auto project = std::make_shared<std::string>();
  cmd->add_option("project", *project, "The project (.mmproj)")->required();
  cmd->callback([project] {
    const auto doc = mm::Document::open(*project);
    const auto stage = mm::compute_global(doc);
    nlohmann::ordered_json out;
    out["constraints"] = mm::global::constraints_json(stage.tree);
    out["leaves"] = mm::global::leaves_json(stage.tree);
    out["correspondence"] = mm::global::correspondence_json(stage.tree, stage.common);
    const auto local = mm::local::compute_local(doc, stage);
    out["local"] = mm::local::local_json(doc, local);
    // Compatible patch layouts of every non-null component pair (4.2.4), or why there is none.
    nlohmann::ordered_json layouts = nlohmann::ordered_json::array();
    for (const auto& pair : local.pairs) {
      nlohmann::ordered_json entry;
      try {
        entry = mm::layout_json(mm::build_compatible_layouts(mm::local::to_layout_input(doc, pair)));
      } catch (const mm::Error& e) {
        entry["status"] = "refused";
        entry["reason"] = e.what();
      }
      nlohmann::ordered_json named;
      named["pair"] = pair.name;
      named.update(entry);
      layouts.push_back(named);
    }
    out["layouts"] = layouts;
    mm::cli::emit(out.dump(2) + "\n");
  });
}

const mm::cli::Registration reg{"correspond", &add_correspond_command};

}  // namespace
