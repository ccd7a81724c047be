// metamorph-cli morph PROJECT --frames N --out DIR: the morph as an OBJ sequence (meta-components as
// groups) and report.json (issue 6). Nothing is written unless every stage succeeded, and a
// failure while writing removes the frames written so far.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "app/cli/command.h"
#include "core/base/error.h"
#include "core/mesh/load.h"
#include "core/project/morph.h"

namespace {

struct Options {
  std::string project, out, method = "linear", mode = "overlay";
  int frames = 30;
};

void progress_bar(const std::string& stage, int done, int total) {
  const int width = 30;
  const int filled = total > 0 ? width * done / total : width;
  std::fprintf(stderr, "\r%-10s [%s%s] %d/%d", stage.c_str(), std::string(filled, '#').c_str(),
               std::string(width - filled, ' ').c_str(), done, total);
  if (done == total) std::fputc('\n', stderr);
  std::fflush(stderr);
}

void run(const Options& o) {
  if (o.frames < 2) throw mm::Error("--frames must be at least 2 (frame 0 is the source, the last the target)");
  if (o.method != "linear")
    throw mm::Error(mm::cat("unknown --method `", o.method, "`; this build supports: linear"));
  const auto t0 = std::chrono::steady_clock::now();
  const auto doc = mm::Document::open(o.project);
  const double load_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (o.mode != "overlay" && o.mode != "resample")
    throw mm::Error(mm::cat("unknown --mode `", o.mode, "`; use overlay (exact) or resample (fast preview)"));
  auto stage = mm::compute_morph(doc, progress_bar, o.mode == "overlay" ? mm::MetaMeshMode::kOverlay : mm::MetaMeshMode::kResample);
  stage.timings.load = load_ms;
  const auto& meta = stage.result.meta;
  const auto check = mm::check_meta_mesh(meta, doc.model(mm::Side::kSource).decomposition.mesh(),
                                         doc.model(mm::Side::kTarget).decomposition.mesh());

  // Frames into a temporary folder beside the output, moved into place at the end.
  const std::filesystem::path out(o.out);
  std::error_code ec;
  std::filesystem::create_directories(out, ec);
  if (ec) throw mm::Error(mm::cat(out.string(), ": cannot create the folder (", ec.message(), ")"));
  const auto temp = out / (".partial-" + std::to_string(::getpid()));
  std::filesystem::create_directories(temp, ec);
  if (ec) throw mm::Error(mm::cat(out.string(), ": cannot write into the folder (", ec.message(), ")"));
  std::vector<std::string> written;
  try {
    const auto t1 = std::chrono::steady_clock::now();
    for (int i = 0; i < o.frames; ++i) {
      const double f = static_cast<double>(i) / (o.frames - 1);
      char name[32];
      std::snprintf(name, sizeof name, "frame_%04d.obj", i);
      mm::write_obj(temp / name, mm::linear_frame(meta, f), stage.node_names, meta.face_component,
                    mm::cat("Metamorph frame ", i, " of ", o.frames, " (f = ", f, ", method ", o.method, ")"));
      written.push_back(name);
      progress_bar("frames", i + 1, o.frames);
    }
    stage.timings.frames = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count();
    auto report = mm::morph_report(doc, stage, check);
    report["frames"] = o.frames;
    report["method"] = o.method;
    report["mode"] = o.mode;
    mm::write_file_atomically(temp / "report.json", report.dump(2) + "\n");
    written.push_back("report.json");
    for (const auto& name : written) std::filesystem::rename(temp / name, out / name);
    std::filesystem::remove_all(temp);
    mm::cli::emit(nlohmann::ordered_json({{"frames", o.frames}, {"out", out.string()}, {"report", (out / "report.json").string()}})
                      .dump(2) +
                  "\n");
  } catch (...) {
    std::filesystem::remove_all(temp, ec);
    for (const auto& name : written) std::filesystem::remove(out / name, ec);
    throw;
  }
}

void add_morph_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("morph", "Compute the morph of a project and write it as an OBJ sequence\n"
                                          "DIR/frame_0000.obj ... (meta-components as groups) with DIR/report.json.");
  auto o = std::make_shared<Options>();
  cmd->add_option("project", o->project, "The project (.mmproj)")->required();
  cmd->add_option("--frames", o->frames, "Number of frames; frame i is at f = i / (N - 1)")->capture_default_str();
  cmd->add_option("--out", o->out, "Output folder")->required();
  cmd->add_option("--method", o->method, "Interpolation method")->capture_default_str();
  cmd->add_option("--mode", o->mode,
                  "overlay: the exact common refinement of both meshes; resample: the source's connectivity mapped onto the\n"
                  "target, smaller and faster, frame 1 approximating the target (report.json gives the error)")
      ->capture_default_str();
  cmd->callback([o] { run(*o); });
}

const mm::cli::Registration reg{"morph", &add_morph_command};

}  // namespace
