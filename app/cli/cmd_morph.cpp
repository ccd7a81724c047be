// metamorph-cli morph PROJECT --frames N --out DIR [--format obj|glb|png] [--method gradient|skeleton|linear]
// [--binding single|double|smooth] [--blend topology|distance|none]: the morph, by the project's
// interpolation settings (the gradient method by default; skeleton-guided, thesis 5.4; linear) or the options that override them,
// as an OBJ sequence (meta-components as groups), as one glTF binary DIR/morph.glb with the frames as morph
// targets and a weights animation (core/project/gltf_export.h, issue 10), or as PNG frames rendered
// without a GPU (core/project/frame_image.h); and report.json (issue 6). Nothing is written unless
// every stage succeeded, and a failure while writing removes the files written so far. report.json
// adds, under "interpolation", the method used and each frame's volume, area, edge-length deviation
// and normal flips (core/interp/frames.h, issue 7).
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "app/cli/command.h"
#include "core/base/error.h"
#include "core/mesh/load.h"
#include "core/interp/frames.h"
#include "core/interp/settings.h"
#include "core/project/frame_image.h"
#include "core/project/gltf_export.h"
#include "core/project/morph.h"

namespace {

struct Options {
  // method, binding, blend: "" keeps the project's interpolation settings.
  std::string project, out, method, binding, blend, mode = "overlay", maps, mesh, format = "obj", size = "960x720";
  int frames = 30;
  // The remesh (issue 16): "" and negative keep the project's meta_mesh settings.
  int vertices = -1;
  double tolerance = -1;
  double duration = 2;  // seconds (glb)
};

// Distinct colours per meta-component for glb and png (hues by the golden angle).
mm::Colour group_colour(size_t i) {
  const double h = std::fmod(0.08 + 0.618033988749895 * static_cast<double>(i), 1.0) * 6;
  const double s = 0.55, v = 0.85, c = v * s, x = c * (1 - std::abs(std::fmod(h, 2.0) - 1)), m = v - c;
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(h) % 6) {
    case 0: r = c, g = x; break;
    case 1: r = x, g = c; break;
    case 2: g = c, b = x; break;
    case 3: g = x, b = c; break;
    case 4: r = x, b = c; break;
    default: r = c, b = x; break;
  }
  return {float(r + m), float(g + m), float(b + m)};
}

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
  if (o.format != "obj" && o.format != "glb" && o.format != "png")
    throw mm::Error(mm::cat("unknown --format `", o.format, "`; use obj (one file per frame), glb (glTF 2.0 binary) or png"));
  int width = 0, height = 0;
  if (o.format == "png" && (std::sscanf(o.size.c_str(), "%dx%d", &width, &height) != 2 || width < 16 || height < 16 ||
                            width > 8192 || height > 8192))
    throw mm::Error(mm::cat("--size `", o.size, "`: expected WxH between 16x16 and 8192x8192, e.g. 960x720"));
  if (o.format == "glb" && !(o.duration > 0)) throw mm::Error("--duration must be positive (seconds)");
  // Options are checked before the project is read (the project's own settings after).
  if (o.mode != "overlay" && o.mode != "resample")
    throw mm::Error(mm::cat("unknown --mode `", o.mode, "`; use overlay (exact) or resample (fast preview)"));
  if (!o.mesh.empty() && o.mesh != "exact" && o.mesh != "remeshed")
    throw mm::Error(mm::cat("unknown --mesh `", o.mesh, "`; use exact (the overlay of both meshes) or remeshed"));
  if (o.vertices < -1) throw mm::Error("--vertices must be positive (0: the larger input's vertex count)");
  if (o.tolerance != -1 && (!(o.tolerance > 0) || o.tolerance >= 0.1))
    throw mm::Error(mm::cat("--tolerance ", o.tolerance, ": give a fraction of the bounding-box diagonal between 0 and 0.1, e.g. 0.002"));
  if (o.mesh == "remeshed" && o.mode != "overlay") throw mm::Error("--mesh remeshed needs --mode overlay (it coarsens the exact overlay)");
  if (!o.maps.empty() && o.maps != "low-distortion" && o.maps != "harmonic")
    throw mm::Error(mm::cat("unknown --maps `", o.maps, "`; use low-distortion (the default) or harmonic"));
  (void)mm::settings_with_overrides({}, o.method, o.binding, o.blend);
  const auto t0 = std::chrono::steady_clock::now();
  auto doc = mm::Document::open(o.project);
  // A one-off override for this run; the project file is not written.
  if (!o.maps.empty()) doc.mutable_project().maps = o.maps;
  if (!o.mesh.empty()) doc.mutable_project().meta_mesh.mesh = o.mesh;
  if (o.vertices >= 0) doc.mutable_project().meta_mesh.vertices = o.vertices;
  if (o.tolerance != -1) doc.mutable_project().meta_mesh.tolerance = o.tolerance;
  const auto settings = mm::settings_with_overrides(mm::interpolation_settings(doc.project(), o.project), o.method,
                                                    o.binding, o.blend);
  const double load_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  auto stage = mm::compute_morph(doc, progress_bar, o.mode == "overlay" ? mm::MetaMeshMode::kOverlay : mm::MetaMeshMode::kResample);
  stage.timings.load = load_ms;
  const auto& meta = stage.result.meta;
  const auto check = mm::check_meta_mesh(meta, doc.model(mm::Side::kSource).decomposition.mesh(),
                                         doc.model(mm::Side::kTarget).decomposition.mesh());
  auto frames = mm::MorphFrames::of(doc, stage.global, meta, settings);
  const std::string method = mm::method_name(settings.method);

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
    if (o.format != "obj") {
      mm::MorphAnimation animation;
      animation.triangles = mm::triangle_indices(meta.mesh);
      animation.face_group = meta.face_component;
      animation.group_names = stage.group_names;
      for (size_t g = 0; g < stage.node_names.size(); ++g) animation.group_colours.push_back(group_colour(g));
      for (int i = 0; i < o.frames; ++i) {
        const double f = static_cast<double>(i) / (o.frames - 1);
        const auto positions = frames.positions(f);
        animation.frames.emplace_back(positions.begin(), positions.end());
        animation.times.push_back(o.duration * f);
      }
      if (o.format == "glb") {
        mm::write_glb(temp / "morph.glb", animation);
        written.push_back("morph.glb");
        progress_bar("glb", 1, 1);
      } else {
        const mm::RasterView view = mm::fit_view(animation.frames);
        std::vector<mm::Colour> face_colour;
        for (int g : animation.face_group) face_colour.push_back(animation.group_colours[g]);
        for (int i = 0; i < o.frames; ++i) {
          char name[32];
          std::snprintf(name, sizeof name, "frame_%04d.png", i);
          mm::write_png_atomically(temp / name, mm::rasterize(animation.triangles, animation.frames[i], face_colour,
                                                              width, height, view));
          written.push_back(name);
          progress_bar("frames", i + 1, o.frames);
        }
      }
    }
    for (int i = 0; o.format == "obj" && i < o.frames; ++i) {
      const double f = static_cast<double>(i) / (o.frames - 1);
      char name[32];
      std::snprintf(name, sizeof name, "frame_%04d.obj", i);
      mm::write_obj(temp / name, meta.mesh, frames.positions(f), stage.group_names, meta.face_component,
                    mm::cat("Metamorph frame ", i, " of ", o.frames, " (t = ", f, ", method ", method, ")"));
      written.push_back(name);
      progress_bar("frames", i + 1, o.frames);
    }
    stage.timings.frames = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count();
    auto report = mm::morph_report(doc, stage, check);
    report["frames"] = o.frames;
    report["method"] = method;
    report["interpolation"] = frames.report();
    report["mode"] = o.mode;
    report["format"] = o.format;
    // Everything degraded, in one list (the correspondence's, then the frames'): never silent.
    for (const auto& w : frames.frame_warnings(stage.node_names)) report["warnings"].push_back(w);
    for (const auto& w : report["warnings"]) std::fprintf(stderr, "warning: %s\n", w.get<std::string>().c_str());
    mm::write_file_atomically(temp / "report.json", report.dump(2) + "\n");
    written.push_back("report.json");
    for (const auto& name : written) std::filesystem::rename(temp / name, out / name);
    std::filesystem::remove_all(temp);
    mm::cli::emit(nlohmann::ordered_json({{"frames", o.frames}, {"format", o.format}, {"out", out.string()}, {"report", (out / "report.json").string()}})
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
  cmd->add_option("--method", o->method,
                  "gradient: every triangle turned and stretched, one solve per frame (ours); skeleton: skeleton-guided\n"
                  "(thesis 5.4); linear: straight lines between source and target positions.\n"
                  "Default: the project's interpolation settings (gradient unless the project says otherwise)");
  cmd->add_option("--binding", o->binding, "single or double binding of vertices to bones (5.4.2, 5.4.3), or smooth (ours: continuous frames along each bone); the skeleton-guided method's, so without --method it picks that method; default: the project's");
  cmd->add_option("--blend", o->blend, "topology, distance or none: blending near component boundaries (5.4.4); the skeleton-guided method's, like --binding; default: the project's");
  cmd->add_option("--mode", o->mode,
                  "overlay: the exact common refinement of both meshes; resample: the source's connectivity mapped onto the\n"
                  "target, smaller and faster, frame 1 approximating the target (report.json gives the error)")
      ->capture_default_str();
  cmd->add_option("--maps", o->maps,
                  "low-distortion: each component pair's target maps, then its source maps, optimised for the distortion\n"
                  "of the map between the two surfaces (report.json param.distortion; more slivers in the exact overlay);\n"
                  "harmonic: the convex-combination maps of thesis 4.2.5. Default: the project's \"maps\"\n"
                  "(low-distortion unless it says otherwise)");
  cmd->add_option("--mesh", o->mesh,
                  "remeshed: a compatible remesh of the overlay at about the inputs' resolution, one connectivity on both\n"
                  "surfaces (issue 16; report.json \"remesh\"); exact: the overlay of both meshes itself (every edge crossing a\n"
                  "vertex), exact at both ends. Default: the project's meta_mesh.mesh (remeshed unless it says otherwise)");
  cmd->add_option("--vertices", o->vertices,
                  "Vertex budget of the remesh; 0: the larger input's vertex count (default: the project's, else 0)");
  cmd->add_option("--tolerance", o->tolerance,
                  "Distance bound of the remesh, a fraction of each end's bounding-box diagonal (default: the project's, else 0.002)");
  cmd->add_option("--format", o->format,
                  "obj: DIR/frame_0000.obj ...; glb: DIR/morph.glb, a glTF 2.0 binary with the frames as morph targets and a\n"
                  "weights animation (Blender, three.js); png: DIR/frame_0000.png ... rendered without a GPU")
      ->capture_default_str();
  cmd->add_option("--size", o->size, "Image size of png frames, WxH")->capture_default_str();
  cmd->add_option("--duration", o->duration, "Length of the glb animation in seconds")->capture_default_str();
  cmd->callback([o] { run(*o); });
}

const mm::cli::Registration reg{"morph", &add_morph_command};

}  // namespace
