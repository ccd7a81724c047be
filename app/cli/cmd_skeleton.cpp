// metamorph-cli skeleton PROJECT --frames N --out DIR: the skeleton morph alone (thesis 5.3.2, the
// early preview available as soon as the global correspondence exists): DIR/skeleton_0000.obj ...,
// each meta-bone an OBJ polyline (`l`) in its own group named "source|target" (e.g. "left|left",
// "central|-"), frame i at time t = i / (N - 1) with the project's bones, keyframes, curves and time
// warps. Prints a JSON summary of the meta-skeleton. Nothing is written unless every frame was.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "app/cli/command.h"
#include "core/base/error.h"
#include "core/interp/stage.h"

namespace {

struct Options {
  std::string project, out;
  int frames = 30;
};

std::string polylines_obj(const mm::SkeletonMorph& morph, const mm::SkeletonPose& pose, const std::string& comment) {
  std::string text = "# " + comment + "\n";
  char line[128];
  int base = 1;
  for (size_t b = 0; b < pose.bones.size(); ++b) {
    text += "g " + mm::describe(morph.skeleton().bones[b].ref) + "\n";
    for (const auto& p : pose.bones[b].points) {
      std::snprintf(line, sizeof line, "v %.17g %.17g %.17g\n", p.x(), p.y(), p.z());
      text += line;
    }
    text += "l";
    for (size_t i = 0; i < pose.bones[b].points.size(); ++i) text += " " + std::to_string(base + static_cast<int>(i));
    text += "\n";
    base += static_cast<int>(pose.bones[b].points.size());
  }
  return text;
}

void run(const Options& o) {
  if (o.frames < 2) throw mm::Error("--frames must be at least 2 (frame 0 is the source skeleton, the last the target's)");
  const auto doc = mm::Document::open(o.project);
  const auto global = mm::compute_global(doc);
  const auto spec = mm::interpolation_spec(doc);
  const mm::SkeletonMorph morph(mm::meta_skeleton(doc, global, spec.skeleton), spec.keyframes,
                                {spec.settings.translation, spec.settings.rotation});
  std::vector<std::string> warnings = morph.warnings();  // the meta-skeleton's, then the morph's

  const std::filesystem::path out(o.out);
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) throw mm::Error(mm::cat(out.string(), ": cannot create the folder (", ec.message(), ")"));
  const auto temp = out / (".partial-skeleton-" + std::to_string(::getpid()));
  std::filesystem::create_directories(temp, ec);
  if (ec) throw mm::Error(mm::cat(out.string(), ": cannot write into the folder (", ec.message(), ")"));
  std::vector<std::string> written;
  try {
    std::vector<double> frames;
    mm::SkeletonPose pose;
    for (int i = 0; i < o.frames; ++i) {
      const double t = static_cast<double>(i) / (o.frames - 1);
      mm::bone_frames(morph, spec.settings, t, frames, i == 0 ? &warnings : nullptr);
      morph.pose(frames, pose);
      char name[40];
      std::snprintf(name, sizeof name, "skeleton_%04d.obj", i);
      mm::write_file_atomically(temp / name, polylines_obj(morph, pose, mm::cat("Metamorph skeleton morph, frame ", i, " of ",
                                                                                 o.frames, " (t = ", t, ")")));
      written.push_back(name);
    }
    for (const auto& name : written) std::filesystem::rename(temp / name, out / name);
    std::filesystem::remove_all(temp);
  } catch (...) {
    std::filesystem::remove_all(temp, ec);
    for (const auto& name : written) std::filesystem::remove(out / name, ec);
    throw;
  }

  const auto& ms = morph.skeleton();
  nlohmann::ordered_json bones = nlohmann::ordered_json::array();
  for (size_t b = 0; b < ms.bones.size(); ++b) {
    const auto& mb = ms.bones[b];
    const int r = ms.traversal.reference[b];
    nlohmann::ordered_json j;
    j["bone"] = mm::describe(mb.ref);
    j["node"] = mb.node;
    j["segments"] = mb.segments();
    j["null"] = mb.null[0] ? nlohmann::ordered_json("source") : mb.null[1] ? nlohmann::ordered_json("target") : nullptr;
    j["automatic"] = {{"source", mb.automatic[0]}, {"target", mb.automatic[1]}};
    j["length"] = {mb.bones[0].length(), mb.bones[1].length()};
    j["reference"] = r >= 0 ? nlohmann::ordered_json(mm::describe(ms.bones[r].ref)) : nlohmann::ordered_json(nullptr);
    bones.push_back(j);
  }
  nlohmann::ordered_json summary;
  summary["frames"] = o.frames;
  summary["out"] = out.string();
  summary["anchor"] = ms.bones.empty() ? nlohmann::ordered_json(nullptr) : nlohmann::ordered_json(mm::describe(ms.bones[ms.traversal.anchor].ref));
  summary["bones"] = bones;
  summary["warnings"] = warnings;
  mm::cli::emit(summary.dump(2) + "\n");
}

void add_skeleton_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("skeleton", "Write the skeleton morph of a project (the meta-skeleton from the global\n"
                                             "correspondence) as OBJ polylines DIR/skeleton_0000.obj ..., one group per meta-bone.");
  auto o = std::make_shared<Options>();
  cmd->add_option("project", o->project, "The project (.mmproj)")->required();
  cmd->add_option("--frames", o->frames, "Number of frames; frame i is at time t = i / (N - 1)")->capture_default_str();
  cmd->add_option("--out", o->out, "Output folder")->required();
  cmd->callback([o] { run(*o); });
}

const mm::cli::Registration reg{"skeleton", &add_skeleton_command};

}  // namespace
