// metamorph-cli correspond PROJECT.mmproj: the correspondence a project deduces, as JSON — the
// global level (constraints, leaves, the complete correspondence; the format of `metamorph-cli
// global`), and the local levels as their stages land.
#include "app/cli/command.h"
#include "core/base/error.h"
#include "core/global/report.h"
#include "core/project/pipeline.h"

namespace {

void add_correspond_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("correspond", "Print the correspondence a project deduces: the constraints, the\n"
                                               "constraint tree's leaves and the complete correspondence (G_st).");
  auto project = std::make_shared<std::string>();
  cmd->add_option("project", *project, "The project (.mmproj)")->required();
  cmd->callback([project] {
    const auto doc = mm::Document::open(*project);
    const auto stage = mm::compute_global(doc);
    nlohmann::ordered_json out;
    out["constraints"] = mm::global::constraints_json(stage.tree);
    out["leaves"] = mm::global::leaves_json(stage.tree);
    out["correspondence"] = mm::global::correspondence_json(stage.tree, stage.common);
    mm::cli::emit(out.dump(2) + "\n");
  });
}

const mm::cli::Registration reg{"correspond", &add_correspond_command};

}  // namespace
