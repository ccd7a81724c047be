#include "gui/frame_view.h"

#include <imgui.h>
#include <imgui_stdlib.h>

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "core/base/error.h"
#include "core/interp/evaluator.h"
#include "core/interp/frames.h"
#include "core/interp/quality.h"
#include "core/interp/stage.h"
#include "core/mesh/load.h"
#include "core/project/commands.h"
#include "core/project/frame_image.h"
#include "core/project/gltf_export.h"
#include "core/project/morph.h"
#include "gui/canvas.h"
#include "gui/renderer.h"
#include "gui/text.h"
#include "gui/worker.h"

namespace mm::gui {

namespace fs = std::filesystem;

const char* export_format_name(ExportFormat f) {
  switch (f) {
    case ExportFormat::kObj:
      return "OBJ sequence";
    case ExportFormat::kGlb:
      return "glTF binary (.glb)";
    case ExportFormat::kPng:
      return "PNG frames";
  }
  return "?";
}

namespace {

constexpr int kQualitySamples = 32;
const glm::vec4 kBoneColour{1.0f, 0.62f, 0.12f, 1.0f};
const glm::vec4 kJointColour{1.0f, 0.95f, 0.8f, 1.0f};

glm::dvec3 to_glm(const Eigen::Vector3d& p) {
  return {p.x(), p.y(), p.z()};
}

Eigen::Vector3d to_eigen(const glm::dvec3& p) {
  return {p.x, p.y, p.z};
}

void probe(const FrameContext& ctx, const std::string& name) {
  if (!ctx.probes) return;
  const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
  (*ctx.probes)[name] = Rect{{a.x, a.y}, {b.x, b.y}};
}

void section(const char* title) {
  ImGui::Spacing();
  ImGui::TextColored(ImVec4(0.65f, 0.78f, 0.95f, 1.0f), "%s", title);
  ImGui::Separator();
}

// What the meta-mesh depends on: the project without the interpolation sections and the colours.
std::string meta_key(const Document& doc) {
  Project p = doc.project();
  p.skeleton = nullptr;
  p.keyframes = nullptr;
  p.interpolation = nullptr;
  p.source.colours.clear();
  p.target.colours.clear();
  return cat(doc.base_dir().string(), "\n", project_text(p));
}

}  // namespace

// One meta-mesh and the snapshot of the document it was computed from. The snapshot is used (and its
// interpolation sections replaced) only by worker jobs, which run one at a time.
struct FrameView::MetaData {
  std::unique_ptr<Document> doc;
  MorphStage stage;
};

// The frame evaluator for one state of the interpolation sections, and its quality samples. The
// evaluator is used only on the worker.
struct FrameView::EvalData {
  std::shared_ptr<MetaData> meta;
  std::unique_ptr<FrameEvaluator> evaluator;
  InterpolationSettings settings;
  QualityCurves quality;
  std::unique_ptr<const SkeletonMorph> morph;  // the evaluator's, for the UI thread (keyframe editing)
  glm::dvec3 lo{0}, hi{0};  // bounding box of the sampled frames (for framing the camera)
};

struct FrameView::FrameResult {
  std::uint64_t serial = 0;  // tells the GPU data whether it holds this frame
  double t = 0;
  std::vector<Eigen::Vector3d> positions;
  MeshGpu::Corners corners;              // the mesh's vertex arrays, built on the worker
  std::vector<glm::vec3> bones, joints;  // bone segments (pairs of ends) and skeletal vertices
};

struct FrameView::Gpu {
  MeshGpu mesh;
  PointBuffer bones, joints;
  std::uint64_t uploaded = 0;  // FrameResult::serial
  bool slots = false;          // face slots of the current meta-mesh uploaded
};

FrameView::FrameView() {
  for (auto& g : gpu_) g = std::make_unique<Gpu>();
  compare_settings_.method = InterpolationMethod::kLinear;
}

FrameView::~FrameView() = default;

void FrameView::document_replaced(const Document* doc) {
  doc_ = doc;
  ++generation_;
  revision_ = ~std::uint64_t{0};
  meta_key_.clear();
  meta_computing_ = false;
  meta_cancelled_ = false;
  meta_.reset();
  tracks_ = {};
  meta_error_.clear();
  spec_error_.clear();
  marks_.clear();
  settings_valid_ = false;
  playback_ = Playback{};
  camera_ = ArcballCamera{};
  for (auto& g : gpu_) *g = Gpu();
  exporting_ = false;
  export_result_.clear();
  export_folder_.clear();
  keyframes_ = {};
  bone_ = vertex_ = -1;
  gizmo_ = 0;
  warp_target_ = -1;
  warp_dirty_ = false;
  curve_drag_ = -1;
  retime_row_ = -1;
  // As `metamorph-cli morph --out out/NAME`: relative to where the editor was started.
  if (doc) export_folder_ = (fs::path("out") / (doc->file().empty() ? "morph" : doc->file().stem().string())).string();
}

bool FrameView::meta_ready() const {
  return meta_ && !meta_computing_ && meta_error_.empty();
}

const std::string& FrameView::error() const {
  return !meta_error_.empty() ? meta_error_ : !spec_error_.empty() ? spec_error_ : tracks_[0].error;
}

const MetaMesh* FrameView::meta() const {
  return meta_ ? &meta_->stage.result.meta : nullptr;
}

const std::vector<std::string>& FrameView::node_names() const {
  static const std::vector<std::string> none;
  return meta_ ? meta_->stage.node_names : none;
}

std::optional<double> FrameView::shown_time() const {
  if (!tracks_[0].shown) return std::nullopt;
  return tracks_[0].shown->t;
}

const std::vector<Eigen::Vector3d>& FrameView::shown_positions() const {
  static const std::vector<Eigen::Vector3d> none;
  return tracks_[0].shown ? tracks_[0].shown->positions : none;
}

std::optional<InterpolationSettings> FrameView::evaluated_settings() const {
  if (!tracks_[0].eval) return std::nullopt;
  return tracks_[0].eval->settings;
}

std::optional<double> FrameView::compare_shown_time() const {
  if (!tracks_[1].shown) return std::nullopt;
  return tracks_[1].shown->t;
}

const std::vector<Eigen::Vector3d>& FrameView::compare_shown_positions() const {
  static const std::vector<Eigen::Vector3d> none;
  return tracks_[1].shown ? tracks_[1].shown->positions : none;
}

std::optional<InterpolationSettings> FrameView::compare_evaluated_settings() const {
  if (!tracks_[1].eval) return std::nullopt;
  return tracks_[1].eval->settings;
}

void FrameView::set_compare(bool on) {
  if (on == compare_) return;
  compare_ = on;
  frame_pending_ = true;  // each half has its own aspect
}

void FrameView::set_compare_settings(InterpolationMethod method, BindingKind binding, BlendMode blend) {
  if (compare_settings_.method == method && compare_settings_.binding == binding && compare_settings_.blend == blend)
    return;
  compare_settings_.method = method;
  compare_settings_.binding = binding;
  compare_settings_.blend = blend;
  ++compare_version_;
}

const QualityCurves& FrameView::quality() const {
  static const QualityCurves none;
  return tracks_[0].eval ? tracks_[0].eval->quality : none;
}

void FrameView::set_time(double t) {
  playback_.t = std::clamp(t, 0.0, 1.0);
}

void FrameView::go_to_frame(int frame) {
  const int n = std::max(2, playback_.frames);
  set_time(static_cast<double>(std::clamp(frame, 0, n - 1)) / (n - 1));
}

int FrameView::frame() const {
  const int n = std::max(2, playback_.frames);
  return static_cast<int>(std::lround(playback_.t * (n - 1)));
}

void FrameView::set_playing(bool on) {
  if (on && !playback_.playing) {
    // Playing from the end starts again (or turns round).
    if (playback_.direction > 0 && playback_.t >= 1) {
      if (playback_.ping_pong)
        playback_.direction = -1;
      else
        playback_.t = 0;
    } else if (playback_.direction < 0 && playback_.t <= 0) {
      playback_.direction = 1;
    }
  }
  playback_.playing = on;
}

void FrameView::advance(double dt) {
  Playback& p = playback_;
  if (!p.playing) return;
  if (!p.ping_pong) p.direction = 1;
  const int n = std::max(2, p.frames);
  double t = p.t + dt * p.speed * p.fps / (n - 1) * p.direction;
  if (t > 1 || t < 0) {
    if (!p.loop) {
      t = std::clamp(t, 0.0, 1.0);
      p.playing = false;
    } else if (p.ping_pong) {
      t = t > 1 ? 2 - t : -t;
      p.direction = -p.direction;
    } else {
      t = t - std::floor(t);
    }
  }
  p.t = std::clamp(t, 0.0, 1.0);
}

// ---- Derived data on the worker ----

void FrameView::sync(FrameContext& ctx) {
  if (!ctx.doc) return;
  const Document& doc = *ctx.doc;
  if (doc.revision() != revision_) {
    revision_ = doc.revision();
    marks_.clear();
    settings_valid_ = false;
    spec_error_.clear();
    try {
      const InterpolationSpec spec = interpolation_spec(doc);
      for (const auto& k : spec.keyframes.bones) marks_.push_back(k.frame);
      for (const auto& k : spec.keyframes.vertices) marks_.push_back(k.frame);
      std::sort(marks_.begin(), marks_.end());
      marks_.erase(std::unique(marks_.begin(), marks_.end()), marks_.end());
      project_settings_ = spec.settings;
      keyframes_ = spec.keyframes;
      settings_valid_ = true;
    } catch (const Error& e) {
      spec_error_ = e.what();
      ctx.error(cat("Frame view: ", e.what()));
    }
    const std::string key = meta_key(doc);
    if (key != meta_key_) {
      request_meta(ctx, key);
    }
  }
  if (meta_ && !meta_computing_ && settings_valid_) {
    request_evaluator(ctx, 0);
    if (compare_) request_evaluator(ctx, 1);
  }
  // One frame at a time per track: a newer request would supersede a running one, and during playback
  // no frame would ever finish on a large mesh. The view shows the last finished frame meanwhile.
  // While a gizmo drag is under way, the mesh as its keyframe would pose it (one preview in flight;
  // the latest drag position next).
  if (preview_morph_ && tracks_[0].eval && !tracks_[0].computing && !tracks_[0].in_flight) {
    request_frame(ctx, 0, preview_morph_);
    preview_morph_.reset();
  }
  for (int k = 0; k < (compare_ ? kTracks : 1); ++k) {
    Track& track = tracks_[k];
    if (track.eval && !track.computing && !track.in_flight && (!track.requested_t || *track.requested_t != playback_.t))
      request_frame(ctx, k);
  }
}

void FrameView::request_meta(FrameContext& ctx, const std::string& key) {
  meta_key_ = key;
  meta_computing_ = true;
  meta_cancelled_ = false;
  meta_error_.clear();
  const Project project = ctx.doc->project();
  const fs::path base = ctx.doc->base_dir();
  const std::string name = ctx.doc->name();
  ctx.worker->submit(
      "frame-meta", "Computing the meta-mesh",
      [this, project, base, name, generation = generation_, error = ctx.error](Worker::Progress& progress) -> Worker::Finish {
        auto data = std::make_shared<MetaData>();
        data->doc = std::make_unique<Document>(Document::from_project(project, base, name));
        data->stage = compute_morph(*data->doc, [&progress](const std::string&, int done, int total) {
          // Cancelled (cancel_meta) or superseded by an edit: stop after this component pair, or
          // within a few milliseconds in the remesh (which reports as it goes, on both threads).
          // Not an mm::Error, which the pipeline would take for a failed pair.
          if (progress.superseded) throw std::runtime_error("the meta-mesh was cancelled");
          progress.fraction = total > 0 ? static_cast<float>(done) / static_cast<float>(total) : -1.0f;
        });
        return [this, data, generation, error] {
          if (generation != generation_) return;  // computed for a document no longer shown
          // The morph's own warnings (a refused pair, a guessed correspondence) in the status bar too.
          if (!data->stage.warnings.empty())
            error(cat("Frame view: ", data->stage.warnings.front(),
                      data->stage.warnings.size() > 1
                          ? cat(" (and ", data->stage.warnings.size() - 1, " more under Warnings)")
                          : std::string()));
          meta_ = data;
          meta_computing_ = false;
          tracks_ = {};  // the next frame requests the evaluators for the current sections
          framed_with_samples_ = false;
          for (auto& g : gpu_) g->slots = false;
          frame_pending_ = true;
        };
      },
      [this, generation = generation_, error = ctx.error](const std::string& message) {
        if (generation != generation_) return;
        meta_computing_ = false;
        meta_error_ = message;
        error(cat("Frame view: the meta-mesh failed: ", message));
      });
}

void FrameView::request_evaluator(FrameContext& ctx, int k) {
  Track& track = tracks_[k];
  const std::string key = k == 0 ? cat(ctx.doc->revision()) : cat(ctx.doc->revision(), "/", compare_version_);
  if (track.requested_for == key) return;
  track.requested_for = key;
  track.computing = true;
  track.error.clear();
  const Project& p = ctx.doc->project();
  // The comparison: the project's settings with another method, binding and blend.
  std::optional<InterpolationSettings> compare;
  if (k == 1) compare = compare_settings_;
  ctx.worker->submit(
      k == 0 ? "frame-evaluator" : "frame-compare-evaluator",
      k == 0 ? "Preparing the frames" : "Preparing the frames to compare",
      [this, k, meta = meta_, skeleton = p.skeleton, keyframes = p.keyframes, interpolation = p.interpolation,
       compare, generation = generation_](Worker::Progress& progress) -> Worker::Finish {
        Project& snapshot = meta->doc->mutable_project();
        snapshot.skeleton = skeleton;
        snapshot.keyframes = keyframes;
        snapshot.interpolation = interpolation;
        InterpolationSpec spec = interpolation_spec(*meta->doc);
        if (compare) {
          spec.settings.method = compare->method;
          spec.settings.binding = compare->binding;
          spec.settings.blend = compare->blend;
        }
        const MetaMesh& m = meta->stage.result.meta;
        MetaSkeleton skeleton = meta_skeleton(*meta->doc, meta->stage.global, spec.skeleton);
        fit_skeleton_to_meta_mesh(skeleton, m, *meta->doc, meta->stage.global);
        const SkeletonMorph morph(std::move(skeleton), spec.keyframes,
                                  {spec.settings.translation, spec.settings.rotation});
        auto data = std::make_shared<EvalData>();
        data->meta = meta;
        data->settings = spec.settings;
        data->evaluator = std::make_unique<FrameEvaluator>(m, morph, spec.settings, spec.keyframes);
        data->morph = std::make_unique<SkeletonMorph>(data->evaluator->morph());
        // Quality over t, measured against the ends (independent of the sampling).
        const QualityMeter meter(m.mesh, m.source_position, m.target_position, m.face_component);
        std::vector<Eigen::Vector3d> current(m.n_vertices());
        QualityCurves& q = data->quality;
        data->lo = glm::dvec3(std::numeric_limits<double>::infinity());
        data->hi = -data->lo;
        for (int i = 0; i < kQualitySamples; ++i) {
          if (progress.superseded) return {};
          const double t = static_cast<double>(i) / (kQualitySamples - 1);
          data->evaluator->evaluate(t, current);
          const FrameQuality f = meter.measure(current, data->evaluator->frame(t));
          q.t.push_back(static_cast<float>(t));
          q.volume.push_back(static_cast<float>(f.volume));
          q.volume_kept.push_back(static_cast<float>(f.volume_blend != 0 ? f.volume / f.volume_blend : 1.0));
          q.area.push_back(static_cast<float>(f.area));
          q.mean_edge_deviation.push_back(static_cast<float>(f.mean_edge_deviation));
          q.max_edge_deviation.push_back(static_cast<float>(f.max_edge_deviation));
          q.flipped.push_back(static_cast<float>(f.flipped));
          q.folds.push_back(static_cast<float>(f.folds));
          q.worst_component.push_back(f.worst_component);
          for (const auto& p : current) {
            data->lo = glm::min(data->lo, to_glm(p));
            data->hi = glm::max(data->hi, to_glm(p));
          }
          progress.fraction = static_cast<float>(i + 1) / kQualitySamples;
        }
        return [this, k, data, generation] {
          if (generation != generation_ || data->meta != meta_) return;
          tracks_[k].eval = data;
          tracks_[k].computing = false;
          if (!framed_with_samples_) frame_pending_ = true;  // the whole morph in view, once per meta-mesh
          tracks_[k].requested_t.reset();  // the frame shown is re-evaluated with the new settings
        };
      },
      [this, k, generation = generation_, error = ctx.error](const std::string& message) {
        if (generation != generation_) return;
        tracks_[k].computing = false;
        tracks_[k].error = message;
        error(cat("Frame view: ", message));
      });
}

void FrameView::request_frame(FrameContext& ctx, int k, std::shared_ptr<const SkeletonMorph> preview) {
  const double t = playback_.t;
  tracks_[k].requested_t = t;
  tracks_[k].in_flight = true;
  ctx.worker->submit(
      k == 0 ? "frame-evaluate" : "frame-compare-evaluate", "Evaluating the frame",
      [this, k, eval = tracks_[k].eval, t, preview, generation = generation_](Worker::Progress&) -> Worker::Finish {
        static std::atomic<std::uint64_t> serial{0};
        auto r = std::make_shared<FrameResult>();
        r->serial = ++serial;
        r->t = t;
        r->positions.resize(eval->evaluator->n_vertices());
        eval->evaluator->evaluate(t, r->positions, preview.get());
        r->corners = MeshGpu::corners(eval->meta->stage.result.meta.mesh, r->positions);
        SkeletonPose pose;
        if (preview) {
          std::vector<double> frames;
          eval->evaluator->bone_frames(t, frames);
          preview->pose(frames, pose);
        } else {
          eval->evaluator->skeleton_pose(t, pose);
        }
        for (const auto& bone : pose.bones) {
          for (size_t i = 0; i + 1 < bone.points.size(); ++i) {
            r->bones.emplace_back(to_glm(bone.points[i]));
            r->bones.emplace_back(to_glm(bone.points[i + 1]));
          }
          for (const auto& p : bone.points) r->joints.emplace_back(to_glm(p));
        }
        return [this, k, r, eval, generation] {
          if (generation != generation_) return;
          tracks_[k].in_flight = false;
          if (eval != tracks_[k].eval) return;  // evaluated with settings no longer current
          tracks_[k].shown = r;
        };
      },
      [this, k, generation = generation_, error = ctx.error](const std::string& message) {
        if (generation != generation_) return;
        tracks_[k].in_flight = false;
        error(cat("Frame view: evaluating the frame failed: ", message));
      });
}

void FrameView::set_method(FrameContext& ctx, const InterpolationSettings& settings) {
  if (!settings_valid_ || settings == project_settings_) return;
  ctx.push(Action::execute(std::make_unique<SetInterpolationSettingsCommand>(settings)));
}

// ---- Export ----

void FrameView::start_export(FrameContext& ctx, ExportFormat format, const fs::path& folder) {
  if (!tracks_[0].eval) {
    ctx.error("Export: the morph is not ready yet");
    return;
  }
  if (folder.empty()) {
    ctx.error("Export: choose a folder first");
    return;
  }
  const int frames = std::max(2, playback_.frames);
  const double duration = (frames - 1) / playback_.fps;
  // Per meta-component colours, as the view draws them.
  std::vector<Colour> group_colours;
  std::vector<std::uint8_t> group_null;  // striped, as the view draws components without counterpart
  const auto& nodes = tracks_[0].eval->meta->stage.global.common.nodes;
  for (size_t g = 0; g < nodes.size(); ++g) {
    group_null.push_back(nodes[g].null() ? 1 : 0);
    glm::vec3 c = palette_colour(static_cast<int>(g));
    if (!nodes[g].source.empty()) {
      if (auto it = colours_.colour[0].find(nodes[g].source[0]); it != colours_.colour[0].end()) c = it->second;
    } else if (!nodes[g].target.empty()) {
      if (auto it = colours_.colour[1].find(nodes[g].target[0]); it != colours_.colour[1].end()) c = it->second;
    }
    group_colours.push_back({c.r, c.g, c.b});
  }
  exporting_ = true;
  export_result_.clear();
  ctx.worker->submit(
      "frame-export", cat("Exporting ", export_format_name(format)),
      [this, eval = tracks_[0].eval, format, folder, frames, duration, group_colours, group_null, size = export_size_,
       generation = generation_](Worker::Progress& progress) -> Worker::Finish {
        const MetaMesh& meta = eval->meta->stage.result.meta;
        const auto& names = eval->meta->stage.group_names;  // ASCII, no spaces: OBJ and glTF group names
        std::error_code ec;
        fs::create_directories(folder, ec);
        if (ec) throw Error(cat(folder.string(), ": cannot create the folder (", ec.message(), ")"));
        static std::atomic<int> counter{0};
        const fs::path temp = folder / cat(".partial-", ::getpid(), "-", counter++);
        fs::create_directories(temp, ec);
        if (ec) throw Error(cat(folder.string(), ": cannot write into the folder (", ec.message(), ")"));
        std::vector<std::string> written;
        auto check_cancelled = [&] {
          if (progress.superseded) throw Error("Export cancelled");
        };
        try {
          std::vector<std::vector<Eigen::Vector3d>> positions;
          for (int i = 0; i < frames; ++i) {
            check_cancelled();
            std::vector<Eigen::Vector3d> p(eval->evaluator->n_vertices());
            eval->evaluator->evaluate(static_cast<double>(i) / (frames - 1), p);
            positions.push_back(std::move(p));
            progress.fraction = 0.5f * static_cast<float>(i + 1) / static_cast<float>(frames);
          }
          const std::vector<std::array<int, 3>> triangles = triangle_indices(meta.mesh);
          char name[32];
          if (format == ExportFormat::kObj) {
            for (int i = 0; i < frames; ++i) {
              check_cancelled();
              std::snprintf(name, sizeof name, "frame_%04d.obj", i);
              write_obj(temp / name, meta.mesh, positions[i], names, meta.face_component,
                        cat("Metamorph frame ", i, " of ", frames, " (t = ", static_cast<double>(i) / (frames - 1),
                            ", method ", method_name(eval->settings.method), ")"));
              written.push_back(name);
              progress.fraction = 0.5f + 0.5f * static_cast<float>(i + 1) / static_cast<float>(frames);
            }
          } else {
            MorphAnimation animation;
            animation.triangles = triangles;
            animation.face_group = meta.face_component;
            animation.group_names = names;
            animation.group_colours = group_colours;
            animation.frames = positions;
            for (int i = 0; i < frames; ++i) animation.times.push_back(duration * i / (frames - 1));
            if (format == ExportFormat::kGlb) {
              write_glb(temp / "morph.glb", animation);
              written.push_back("morph.glb");
            } else {
              const RasterView view = fit_view(animation.frames);
              std::vector<Colour> face_colour;
              std::vector<std::uint8_t> face_striped;
              for (int g : animation.face_group) {
                face_colour.push_back(group_colours.at(g));
                face_striped.push_back(group_null.at(g));
              }
              for (int i = 0; i < frames; ++i) {
                check_cancelled();
                std::snprintf(name, sizeof name, "frame_%04d.png", i);
                write_png_atomically(temp / name, rasterize(triangles, positions[i], face_colour, size[0], size[1], view, face_striped));
                written.push_back(name);
                progress.fraction = 0.5f + 0.5f * static_cast<float>(i + 1) / static_cast<float>(frames);
              }
            }
          }
          check_cancelled();
          for (const auto& n : written) fs::rename(temp / n, folder / n);
          fs::remove_all(temp, ec);
        } catch (...) {
          fs::remove_all(temp, ec);
          for (const auto& n : written) fs::remove(folder / n, ec);
          throw;
        }
        const std::string result = cat("Exported ", written.size(), written.size() == 1 ? " file" : " files", " (",
                                       export_format_name(format), ") to ", folder.string());
        return [this, result, generation] {
          if (generation != generation_) return;
          exporting_ = false;
          export_result_ = result;
        };
      },
      [this, generation = generation_, error = ctx.error](const std::string& message) {
        if (generation != generation_) return;
        exporting_ = false;
        export_result_ = message;
        error(cat("Export failed: ", message));
      });
}

void FrameView::supersede(FrameContext& ctx, const char* channel, const char* label, std::function<void()> then) {
  ctx.worker->cancel(channel, label, [this, then = std::move(then), generation = generation_] {
    if (generation == generation_) then();
  });
}

void FrameView::cancel_meta(FrameContext& ctx) {
  if (!meta_computing_) return;
  // The running job stops after its current component pair or in the remesh (or never starts);
  // nothing of it is kept, and no older morph is shown for the edited document.
  supersede(ctx, "frame-meta", "Cancelling the meta-mesh", [this] {
    meta_computing_ = false;
    meta_cancelled_ = true;
    meta_.reset();
    tracks_ = {};
  });
}

void FrameView::cancel_export(FrameContext& ctx) {
  if (!exporting_) return;
  // The running export stops at its next frame.
  supersede(ctx, "frame-export", "Cancelling the export", [this] {
    exporting_ = false;
    export_result_ = "Export cancelled; no files were written";
  });
}

// ---- UI ----

void FrameView::frame_camera() {
  if (!meta_) return;
  // Every sampled frame of the methods shown (a morph may leave the source's and target's bounds),
  // else the source and target surfaces.
  std::vector<glm::dvec3> points;
  for (int k = 0; k < (compare_ ? kTracks : 1); ++k)
    if (const auto& e = tracks_[k].eval) {
      for (int i = 0; i < 8; ++i)
        points.emplace_back((i & 1) ? e->hi.x : e->lo.x, (i & 2) ? e->hi.y : e->lo.y, (i & 4) ? e->hi.z : e->lo.z);
      framed_with_samples_ = true;
    }
  if (points.empty()) {
    const MetaMesh& m = meta_->stage.result.meta;
    for (const auto& p : m.source_position) points.push_back(to_glm(p));
    for (const auto& p : m.target_position) points.push_back(to_glm(p));
  }
  const glm::vec2 size = track_rect(0).size();
  camera_.reset_orientation();
  camera_.frame(points, std::max(size.x, 1.0f) / std::max(size.y, 1.0f));
}

void FrameView::draw(FrameContext& ctx, const Rect& area, const ComponentColours& colours) {
  doc_ = ctx.doc;
  colours_ = colours;
  const double dt = last_time_ < 0 ? 0.0 : std::clamp(ctx.time - last_time_, 0.0, 0.25);
  last_time_ = ctx.time;
  advance(dt);
  sync(ctx);

  const float scale = ctx.ui_scale;
  const float panel_width = std::round(std::min(320 * scale, area.size().x * 0.4f));
  const float timeline_height = std::round(ImGui::GetFrameHeightWithSpacing() * 2 + 16 * scale);
  const Rect panel{area.min, {area.min.x + panel_width, area.max.y}};
  const Rect timeline{{panel.max.x, area.max.y - timeline_height}, area.max};
  viewport_ = Rect{{panel.max.x, area.min.y}, {area.max.x, timeline.min.y}};
  draw_viewport(ctx);
  draw_panel(ctx, panel);
  draw_timeline(ctx, timeline);

  const ImGuiIO& io = ImGui::GetIO();
  if (ctx.doc && !io.WantTextInput && !ImGui::IsPopupOpen("", ImGuiPopupFlags_AnyPopupId) && !io.KeyCtrl) {
    if (ImGui::IsKeyPressed(' ', false)) set_playing(!playback_.playing);
    if (ImGui::IsKeyPressed(key::kLeft)) go_to_frame(frame() - 1);
    if (ImGui::IsKeyPressed(key::kRight)) go_to_frame(frame() + 1);
    if (ImGui::IsKeyPressed(key::kHome, false)) set_time(0);
    if (ImGui::IsKeyPressed(key::kEnd, false)) set_time(1);
    if (ImGui::IsKeyPressed('F', false)) frame_camera();
  }
}

void FrameView::draw_viewport(FrameContext& ctx) {
  const glm::vec2 size = viewport_.size();
  if (size.x < 4 || size.y < 4) return;
  if (frame_pending_) {
    frame_camera();
    frame_pending_ = false;
  }
  const CanvasInput in = begin_canvas("##frame-viewport", viewport_);
  probe(ctx, "frame/viewport");
  const ImGuiIO& io = ImGui::GetIO();
  const glm::dvec2 local = in.local, vp = in.size;
  if (ImGui::IsItemActivated()) {
    button_ = pressed_button();
    last_ = local;
    if (button_ == 0 && io.KeyCtrl) {
      pick(local);  // Ctrl+click: the vertex under the mouse and its meta-bone
      button_ = -1;
    } else if (button_ == 0 && panel_ == FramePanel::kKeyframes) {
      glm::dvec3 world, along;
      glm::dvec2 c, handle;
      const std::optional<double> f = bone_frame(bone_);
      if (vertex_handle(handle) && glm::distance(local, handle) < 9 * ctx.ui_scale) {
        // A press on the selected vertex's handle drags the vertex (a vertex keyframe on release).
        gizmo_ = 4;
        gizmo_from_ = gizmo_to_ = local;
        button_ = -1;
      } else if (f && *f > 0 && *f < 1 && gizmo_centre(world, c, along)) {
        const double radius = 60 * ctx.ui_scale;
        glm::dvec2 tip = c + glm::dvec2(radius * 1.5, 0);
        const double len = std::max(glm::distance(camera_.eye(), world), 1e-9) * 0.2;
        if (const auto s = camera_.project(world + along * len, vp); s && glm::distance(*s, c) > 1)
          tip = c + glm::normalize(*s - c) * (radius * 1.5);
        const double d = glm::distance(local, c);
        gizmo_ = glm::distance(local, tip) < 10 * ctx.ui_scale ? 3
                 : d < 10 * ctx.ui_scale                       ? 2
                 : std::abs(d - radius) < 7 * ctx.ui_scale     ? 1
                                                               : 0;
        if (gizmo_) {
          gizmo_from_ = gizmo_to_ = local;
          button_ = -1;
        }
      }
    }
  }
  if (ImGui::IsItemActive() && gizmo_) gizmo_to_ = local;
  if (ImGui::IsItemDeactivated() && gizmo_ == 4) {
    // The vertex moves in the plane through it facing the eye, as far as the mouse moved.
    glm::dvec2 handle;
    if (gizmo_to_ != gizmo_from_ && vertex_handle(handle)) {
      const glm::dvec3 p = to_glm(shown_positions()[vertex_]);
      key_vertex(ctx, vertex_, to_eigen(p + camera_.drag_offset(p, gizmo_from_, gizmo_to_, vp)));
    }
    gizmo_ = 0;
  }
  if (ImGui::IsItemActive() && gizmo_ >= 1 && gizmo_ <= 3) update_gizmo_preview(vp);
  if (ImGui::IsItemDeactivated() && gizmo_) {
    try {
      if (auto key = gizmo_keyframe(vp)) ctx.push(Action::execute(std::make_unique<SetBoneKeyframeCommand>(std::move(*key))));
    } catch (const Error& e) {
      ctx.error(cat("Keyframe: ", e.what()));
    }
    gizmo_ = 0;
    gizmo_preview_.clear();
    preview_to_ = glm::dvec2(-1e30);
    preview_morph_.reset();
    // The frame shown may be a preview: evaluate it again. (With the keyframe set, the evaluator is
    // remade first, the project having changed; if the drag set none, or the command was refused,
    // the frame is evaluated as it was.)
    if (previewed_) tracks_[0].requested_t.reset();
    previewed_ = false;
  }
  if (ImGui::IsItemActive() && button_ >= 0 && local != last_) {
    drag_camera(camera_, button_, last_, local, vp);
    last_ = local;
  }
  if (ImGui::IsItemDeactivated()) button_ = -1;
  if (in.hovered && io.MouseWheel != 0) camera_.zoom(io.MouseWheel);

  if (panel_ == FramePanel::kKeyframes) {
    draw_gizmo_preview(ctx);
    draw_gizmo(ctx);
    draw_vertex_handle(ctx);
  }
  // Headers (the method of each half) and the state of the computation.
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const float scale = ctx.ui_scale;
  const ImVec2 origin(viewport_.min.x, viewport_.min.y);
  for (int k = 0; k < (compare_ ? kTracks : 1); ++k) {
    const Track& track = tracks_[k];
    std::string header = compare_ ? (k == 0 ? "Project" : "Compare") : "Frame view";
    if (track.eval) {
      const InterpolationSettings& es = track.eval->settings;
      header += cat("  |  ", method_name(es.method),
                    es.method == InterpolationMethod::kSkeleton
                        ? cat(", ", binding_name(es.binding), " binding, blend ", blend_name(es.blend))
                        : std::string());
    }
    if (!compare_)
      header += cat("  |  t = ", std::round(playback_.t * 1000) / 1000, ", frame ", frame(), " of ",
                    std::max(2, playback_.frames) - 1);
    const Rect r = track_rect(k);
    const ImVec2 at(r.min.x, r.min.y);
    draw->PushClipRect(ImVec2(r.min.x, r.min.y), ImVec2(r.max.x, r.max.y), true);
    const ImVec2 text_size = ImGui::CalcTextSize(header.c_str());
    const ImVec2 pad(8 * scale, 5 * scale);
    draw->AddRectFilled(ImVec2(at.x + pad.x * 0.5f, at.y + pad.y * 0.5f),
                        ImVec2(at.x + pad.x * 1.5f + text_size.x, at.y + pad.y * 1.5f + text_size.y),
                        IM_COL32(20, 22, 26, 170), 4 * scale);
    draw->AddText(ImVec2(at.x + pad.x, at.y + pad.y), IM_COL32(230, 232, 236, 255), header.c_str());
    draw->PopClipRect();
  }
  if (compare_)
    draw->AddLine(ImVec2(track_rect(1).min.x - 1, viewport_.min.y), ImVec2(track_rect(1).min.x - 1, viewport_.max.y),
                  IM_COL32(10, 10, 12, 255), 2);
  std::string centre;
  if (!ctx.doc)
    centre = "Open a project to see its morph";
  else if (meta_computing_)
    centre = "Computing the meta-mesh...";
  else if (meta_cancelled_)
    centre = "Cancelled: Compute the morph (Morph tab) to see it";
  else if (!error().empty())
    centre = "The morph cannot be shown (see the status bar)";
  else if (!tracks_[0].shown)
    centre = "Preparing the frames...";
  if (!centre.empty()) {
    const ImVec2 sz = ImGui::CalcTextSize(centre.c_str());
    draw->AddText(ImVec2(origin.x + (size.x - sz.x) / 2, origin.y + (size.y - sz.y) / 2), IM_COL32(200, 204, 210, 255),
                  centre.c_str());
  }
  ImGui::End();
}

void FrameView::draw_panel(FrameContext& ctx, const Rect& rect) {
  ImGui::SetNextWindowPos(ImVec2(rect.min.x, rect.min.y));
  ImGui::SetNextWindowSize(ImVec2(rect.size().x, rect.size().y));
  ImGui::Begin("Frame##panel", nullptr,
               ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                   ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoBringToFrontOnFocus);
  const ImGuiTabItemFlags pending = panel_pending_ ? ImGuiTabItemFlags_SetSelected : 0;
  if (ImGui::BeginTabBar("##frame-tabs")) {
    const std::pair<FramePanel, const char*> tabs[] = {
        {FramePanel::kMorph, "Morph"}, {FramePanel::kKeyframes, "Keyframes"}, {FramePanel::kTimeWarp, "Time warp"}};
    for (const auto& [which, title] : tabs) {
      const bool open = ImGui::BeginTabItem(title, nullptr, panel_ == which ? pending : 0);
      probe(ctx, cat("frame/tab/", which == FramePanel::kMorph ? "morph" : which == FramePanel::kKeyframes ? "keyframes" : "warp"));
      if (!open) continue;
      if (!panel_pending_) panel_ = which;
      if (which == FramePanel::kMorph) draw_morph_tab(ctx);
      if (which == FramePanel::kKeyframes) draw_keyframe_tab(ctx);
      if (which == FramePanel::kTimeWarp) draw_warp_tab(ctx);
      ImGui::EndTabItem();
    }
    ImGui::EndTabBar();
  }
  panel_pending_ = false;
  ImGui::End();
}

namespace {
std::string decimals2(double v) {
  char out[32];
  std::snprintf(out, sizeof out, "%.2f", v);
  return out;
}
}  // namespace

std::vector<std::string> FrameView::warnings() const {
  std::vector<std::string> out;
  if (!meta_ || !tracks_[0].eval) return out;
  for (const auto& w : meta_->stage.warnings) out.push_back(w);
  for (const auto& w : tracks_[0].eval->evaluator->warnings()) out.push_back(w);
  // The frames among the samples, each figure at its worst sample, with the thresholds of
  // MorphFrames::frame_warnings (report.json).
  const QualityCurves& q = tracks_[0].eval->quality;
  if (q.empty()) return out;
  // The worst sample of a series, its time, and where it goes most wrong (" in `tail ↔ tail`").
  struct Worst {
    float value, t;
    std::string where;
  };
  auto worst = [&](const std::vector<float>& v, bool lowest) {
    const auto it = lowest ? std::min_element(v.begin(), v.end()) : std::max_element(v.begin(), v.end());
    const size_t i = static_cast<size_t>(it - v.begin());
    const int c = i < q.worst_component.size() ? q.worst_component[i] : -1;
    const auto& names = meta_->stage.node_names;
    return Worst{*it, q.t[i], c >= 0 && static_cast<size_t>(c) < names.size() ? cat(" in ", names[c]) : std::string()};
  };
  std::vector<std::string> what;
  if (const Worst w = worst(q.volume_kept, true); w.value < MorphFrames::kMinVolumeKept)
    what.push_back(cat("keeps ", std::lround(100 * w.value), " % of the blend of the end volumes at t = ", decimals2(w.t),
                       " (the body collapses", w.where.empty() ? "" : cat("; most distorted", w.where), ")"));
  if (const Worst w = worst(q.folds, false); w.value > 0)
    what.push_back(cat("has ", count(std::lround(w.value), "fold"), " that neither input has at t = ", decimals2(w.t),
                       w.where.empty() ? "" : cat(", most", w.where)));
  if (const Worst w = worst(q.flipped, false); w.value > 0)
    what.push_back(cat("has ", count(std::lround(w.value), "triangle"), " facing away from both ends at t = ",
                       decimals2(w.t), w.where.empty() ? "" : cat(", most", w.where)));
  if (!what.empty()) {
    std::string text = "The morph ";
    for (size_t k = 0; k < what.size(); ++k) text += (k ? (k + 1 == what.size() ? " and " : ", ") : "") + what[k];
    out.push_back(text + " (see Quality over t); compare another method, or add keyframes or feature pairs there");
  }
  return out;
}

void FrameView::draw_morph_tab(FrameContext& ctx) {
  const bool ready = ctx.doc && settings_valid_;
  // Warnings first, where they are seen: a refused pair, a guessed correspondence, collapsing or
  // folding frames (never silent: they are in report.json too). A box of fixed height, so that
  // nothing below it moves when they change (they change when new samples arrive, not on a click).
  section("Warnings");
  {
    const auto list = warnings();
    ImGui::BeginChild("##warnings", ImVec2(0, ImGui::GetTextLineHeightWithSpacing() * 4.6f), true);
    ImGui::PushTextWrapPos(0);
    if (meta_computing_) {
      ImGui::TextDisabled("Computing the meta-mesh (progress in the status bar)...");
      if (ImGui::SmallButton("Cancel")) cancel_meta(ctx);
      probe(ctx, "frame/meta/cancel");
    } else if (meta_cancelled_) {
      ImGui::TextDisabled("The meta-mesh was cancelled: nothing is shown.");
      if (ImGui::SmallButton("Compute the morph") && ctx.doc) request_meta(ctx, meta_key(*ctx.doc));
      probe(ctx, "frame/meta/compute");
    } else if (list.empty()) {
      ImGui::TextDisabled("%s", tracks_[0].eval ? "None: no refused pair, no guessed correspondence, and no sampled frame "
                                                  "collapses, folds or faces away."
                                                : "Checked when the frames are sampled.");
    }
    for (const auto& w : list) {
      ImGui::Bullet();
      ImGui::TextColored(ImVec4(0.95f, 0.78f, 0.45f, 1), "%s", w.c_str());
    }
    ImGui::PopTextWrapPos();
    ImGui::EndChild();
    if (!list.empty()) probe(ctx, "frame/warnings");
  }
  ImGui::BeginDisabled(!ready);

  // The mesh the morph uses (issues 15 and 16): a change is a command, and the meta-mesh is built again.
  if (ctx.doc) {
    section("Meta-mesh");
    const Project& project = ctx.doc->project();
    auto set = [&](std::string maps, Project::MetaMeshSpec mesh) {
      if (maps != project.maps || mesh != project.meta_mesh)
        ctx.push(Action::execute(std::make_unique<SetMetaMeshSettingsCommand>(std::move(maps), std::move(mesh))));
    };
    const bool remeshed = project.meta_mesh.mesh == "remeshed";
    if (ImGui::RadioButton("Exact overlay", !remeshed)) set(project.maps, {"exact", project.meta_mesh.vertices, project.meta_mesh.tolerance});
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("The common refinement of both meshes (thesis 4.2.5): every crossing of a source and a target\n"
                        "edge is a vertex, so it is exact at both ends but large and full of thin triangles.");
    probe(ctx, "frame/mesh/exact");
    ImGui::SameLine();
    if (ImGui::RadioButton("Remeshed", remeshed)) set(project.maps, {"remeshed", project.meta_mesh.vertices, project.meta_mesh.tolerance});
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("The overlay coarsened to about the inputs' resolution (ours, issue 16): every vertex still on\n"
                        "both surfaces, both meshes within the tolerance of it (0.2 %% of the size unless the project\n"
                        "says otherwise), feature vertices, feature lines and component boundaries kept. Fewer\n"
                        "folds mid-morph; exports use it too.");
    probe(ctx, "frame/mesh/remeshed");
    bool low = project.maps == "low-distortion";
    if (ImGui::Checkbox("Low-distortion maps", &low)) set(low ? "low-distortion" : "harmonic", project.meta_mesh);
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("Optimise each component pair's maps for the distortion of the map between the two surfaces\n"
                        "(ours, issue 15; report.json param.distortion); off: the thesis's convex-combination maps.");
    probe(ctx, "frame/maps/low-distortion");
  }

  section("Method");
  InterpolationSettings s = project_settings_;
  const bool linear = s.method == InterpolationMethod::kLinear;
  if (ImGui::RadioButton("Linear", ready && linear)) {
    s.method = InterpolationMethod::kLinear;
    set_method(ctx, s);
  }
  probe(ctx, "frame/method/linear");
  ImGui::SameLine();
  const bool gradient = s.method == InterpolationMethod::kGradient;
  if (ImGui::RadioButton("Gradient", ready && gradient)) {
    s.method = InterpolationMethod::kGradient;
    set_method(ctx, s);
  }
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("The default. Ours (after Alexa et al. 2000, Xu et al. 2005): every triangle turns and stretches\n"
                      "from its source to its target shape, one solve per frame stitches them; keeps the volume and\n"
                      "does not fold where the skeleton-guided morph does. It follows the turns of bone keyframes,\n"
                      "vertex keyframes and time warps; bone keyframes that move a bone only the skeleton-guided\n"
                      "method follows.");
  probe(ctx, "frame/method/gradient");
  ImGui::TextUnformatted("Skeleton-guided, binding:");
  // Thesis 5.4.2 and 5.4.3, then ours (binding.h).
  const struct {
    BindingKind kind;
    const char* label;
    const char* probe;
    const char* tip;
  } bindings[] = {
      {BindingKind::kSingle, "single", "frame/method/single", "Algorithms 5.1, 5.2: each vertex bound to the segment of its nearest skeletal point"},
      {BindingKind::kDouble, "double", "frame/method/double",
       "Algorithms 5.3, 5.4: bound to two segments near a joint, the placements blended"},
      {BindingKind::kSmooth, "smooth", "frame/method/smooth",
       "Ours: bound to frames that turn smoothly along each bone, so a vertex does not jump where its\n"
       "skeletal point crosses a joint; on T-U fewer folds and stretched edges than double binding"},
  };
  for (const auto& b : bindings) {
    if (b.kind != BindingKind::kSingle) ImGui::SameLine();
    if (ImGui::RadioButton(b.label, ready && s.method == InterpolationMethod::kSkeleton && s.binding == b.kind)) {
      s.method = InterpolationMethod::kSkeleton;
      s.binding = b.kind;
      set_method(ctx, s);
    }
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", b.tip);
    probe(ctx, b.probe);
  }
  ImGui::BeginDisabled(s.method != InterpolationMethod::kSkeleton);
  bool blend = s.blend != BlendMode::kNone;
  if (ImGui::Checkbox("Blend at component boundaries", &blend)) {
    s = project_settings_;
    s.blend = blend ? BlendMode::kDistance : BlendMode::kNone;
    set_method(ctx, s);
  }
  probe(ctx, "frame/blend");
  if (blend && ImGui::RadioButton("by distance", s.blend == BlendMode::kDistance)) {
    s = project_settings_;
    s.blend = BlendMode::kDistance;
    set_method(ctx, s);
  }
  if (blend) ImGui::SameLine();
  if (blend && ImGui::RadioButton("by edges (topology)", s.blend == BlendMode::kTopology)) {
    s = project_settings_;
    s.blend = BlendMode::kTopology;
    set_method(ctx, s);
  }
  ImGui::EndDisabled();

  section("Show");
  if (ImGui::RadioButton("Mesh", show_ == FrameShow::kMesh)) show_ = FrameShow::kMesh;
  probe(ctx, "frame/show/mesh");
  ImGui::SameLine();
  if (ImGui::RadioButton("Skeleton", show_ == FrameShow::kSkeleton)) show_ = FrameShow::kSkeleton;
  probe(ctx, "frame/show/skeleton");
  ImGui::SameLine();
  if (ImGui::RadioButton("Both", show_ == FrameShow::kBoth)) show_ = FrameShow::kBoth;
  probe(ctx, "frame/show/both");

  section("Compare");
  bool compare = compare_;
  if (ImGui::Checkbox("Side by side with", &compare)) set_compare(compare);
  probe(ctx, "frame/compare");
  {
    const InterpolationSettings& c = compare_settings_;
    const bool c_linear = c.method == InterpolationMethod::kLinear;
    ImGui::SameLine();
    const char* labels[] = {"linear", "single binding", "double binding", "smooth binding", "gradient"};
    const BindingKind kinds[] = {BindingKind::kDouble /* unused: linear */, BindingKind::kSingle, BindingKind::kDouble,
                                 BindingKind::kSmooth, c.binding /* unused: gradient */};
    int choice = c_linear                                       ? 0
                 : c.method == InterpolationMethod::kGradient   ? 4
                 : c.binding == BindingKind::kSingle            ? 1
                 : c.binding == BindingKind::kDouble            ? 2
                                                                : 3;
    ImGui::SetNextItemWidth(-1);
    if (ImGui::Combo("##compare-method", &choice, labels, 5))
      set_compare_settings(choice == 0   ? InterpolationMethod::kLinear
                           : choice == 4 ? InterpolationMethod::kGradient
                                         : InterpolationMethod::kSkeleton,
                           kinds[choice], c.blend);
    bool c_blend = c.blend != BlendMode::kNone;
    ImGui::BeginDisabled(c.method != InterpolationMethod::kSkeleton);
    if (ImGui::Checkbox("Blend##compare", &c_blend))
      set_compare_settings(c.method, c.binding, c_blend ? BlendMode::kDistance : BlendMode::kNone);
    ImGui::EndDisabled();
    ImGui::SameLine();
    ImGui::TextDisabled("(not saved)");
  }

  section("Quality over t");
  const QualityCurves& q = quality();
  if (q.empty()) {
    ImGui::TextDisabled(tracks_[0].computing || meta_computing_ ? "Sampling..." : "No samples yet");
  } else {
    const float width = ImGui::GetContentRegionAvail().x;
    const float height = 38 * ctx.ui_scale;
    const int at = std::clamp(static_cast<int>(std::lround(playback_.t * (kQualitySamples - 1))), 0,
                              static_cast<int>(q.t.size()) - 1);
    // Each plot: the figure at the current time in the overlay, with its unit; hovering explains it
    // and gives its range over t. `scale` converts the samples into the unit shown (fractions to %).
    auto plot = [&](const char* id, const char* label, const std::vector<float>& values, const char* format,
                    const char* unit, double scale, const char* explanation) {
      const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
      const float pad = std::max((*hi - *lo) * 0.08f, std::abs(*hi) * 1e-4f + 1e-9f);
      auto text = [&](double v) {
        char out[48];
        std::snprintf(out, sizeof out, format, v * scale);
        return cat(out, unit);
      };
      const std::string overlay = cat(label, ": ", text(values[at]));
      ImGui::PlotLines(id, values.data(), static_cast<int>(values.size()), 0, overlay.c_str(), *lo - pad, *hi + pad,
                       ImVec2(width, height));
      probe(ctx, cat("frame/plot/", id + 2));
      // The current time as a vertical line.
      const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
      const float x = a.x + static_cast<float>(playback_.t) * (b.x - a.x);
      ImGui::GetWindowDrawList()->AddLine(ImVec2(x, a.y), ImVec2(x, b.y), IM_COL32(255, 200, 80, 200), 1.5f);
      if (ImGui::IsItemHovered()) {
        ImGui::BeginTooltip();
        ImGui::PushTextWrapPos(ImGui::GetFontSize() * 24);
        ImGui::TextUnformatted(explanation);
        ImGui::Text("Over t from 0 to 1 (%d samples): %s to %s; at t = %.3f: %s.", kQualitySamples,
                    text(*lo).c_str(), text(*hi).c_str(), playback_.t, text(values[at]).c_str());
        ImGui::PopTextWrapPos();
        ImGui::EndTooltip();
      }
    };
    const std::vector<float>* series[] = {&q.volume_kept, &q.area, &q.mean_edge_deviation, &q.flipped, &q.folds};
    static_assert(std::size(series) == 5, "one series per quality plot");
    for (size_t i = 0; i < quality_plots().size(); ++i) {
      const QualityPlot& p = quality_plots()[i];
      plot(p.id, p.label, *series[i], p.format, p.unit, p.scale, p.explanation);
    }
  }
  ImGui::EndDisabled();

  section("Export");
  ImGui::BeginDisabled(!tracks_[0].eval || exporting_);
  ImGui::SetNextItemWidth(-1);
  if (ImGui::BeginCombo("##format", export_format_name(export_format_))) {
    for (ExportFormat f : {ExportFormat::kObj, ExportFormat::kGlb, ExportFormat::kPng})
      if (ImGui::Selectable(export_format_name(f), f == export_format_)) export_format_ = f;
    ImGui::EndCombo();
  }
  ImGui::TextUnformatted("Folder");
  ImGui::SetNextItemWidth(-1);
  ImGui::InputText("##folder", &export_folder_);
  probe(ctx, "frame/export/folder");
  ImGui::TextDisabled("%s (the frame count below the view)", count(std::max(2, playback_.frames), "frame").c_str());
  if (ImGui::Button("Export")) start_export(ctx, export_format_, export_folder_);
  probe(ctx, "frame/export");

  ImGui::EndDisabled();
  if (exporting_) {
    ImGui::SameLine();
    if (ImGui::Button("Cancel")) cancel_export(ctx);
    probe(ctx, "frame/export/cancel");
  }
  if (export_format_ == ExportFormat::kPng) {
    // Below the buttons, so that they stay where they are whatever the format.
    ImGui::BeginDisabled(exporting_);
    const float field = ImGui::GetFontSize() * 4.5f;
    const char* labels[2] = {"width", "height"};
    for (int k = 0; k < 2; ++k) {
      if (k) ImGui::SameLine();
      ImGui::SetNextItemWidth(field);
      if (ImGui::InputInt(cat(labels[k], "##png").c_str(), &export_size_[k], 0, 0))
        export_size_[k] = std::clamp(export_size_[k], 16, 8192);
      probe(ctx, cat("frame/export/png-", labels[k]));
      if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s of the PNG frames, pixels (16 to 8192)", k ? "Height" : "Width");
    }
    ImGui::SameLine();
    ImGui::TextDisabled("px");
    ImGui::EndDisabled();
  }
  if (!export_result_.empty()) {
    ImGui::PushTextWrapPos(0);
    ImGui::TextDisabled("%s", export_result_.c_str());
    ImGui::PopTextWrapPos();
  }
}

void FrameView::draw_timeline(FrameContext& ctx, const Rect& rect) {
  ImGui::SetNextWindowPos(ImVec2(rect.min.x, rect.min.y));
  ImGui::SetNextWindowSize(ImVec2(rect.size().x, rect.size().y));
  ImGui::Begin("##timeline", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings |
                   ImGuiWindowFlags_NoBringToFrontOnFocus);
  const float scale = ctx.ui_scale;
  Playback& p = playback_;
  const int n = std::max(2, p.frames);
  ImGui::BeginDisabled(!tracks_[0].eval);
  if (ImGui::Button(p.playing ? "Pause" : "Play", ImVec2(64 * scale, 0))) set_playing(!p.playing);
  probe(ctx, "frame/play");
  ImGui::SameLine();
  // The timeline: t in [0, 1], keyframes marked below the slider.
  const float room = ImGui::GetContentRegionAvail().x;
  ImGui::SetNextItemWidth(room);
  float t = static_cast<float>(p.t);
  char label[64];
  std::snprintf(label, sizeof label, "t = %.3f   frame %d / %d", p.t, frame(), n - 1);
  if (ImGui::SliderFloat("##t", &t, 0.0f, 1.0f, label, ImGuiSliderFlags_AlwaysClamp)) {
    p.playing = false;
    set_time(t);
  }
  probe(ctx, "frame/timeline");
  {
    const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
    const float grab = ImGui::GetStyle().GrabMinSize * 0.5f + ImGui::GetStyle().FramePadding.y;
    ImDrawList* draw = ImGui::GetWindowDrawList();
    const TimeWarp& warp = project_settings_.time_warp;
    const bool warped = settings_valid_ && !warp.identity();
    auto x_of = [&](double t) { return a.x + grab + static_cast<float>(t) * (b.x - a.x - 2 * grab); };
    // The whole-morph time warp f = W(t) (thesis 5.5) as a curve across the slider, frame 0 at the
    // bottom and frame 1 at the top.
    if (warped) {
      std::vector<ImVec2> curve;
      for (int i = 0; i <= 64; ++i) {
        const double t = i / 64.0;
        curve.emplace_back(x_of(t), b.y - 2 - static_cast<float>(warp(t)) * (b.y - a.y - 4));
      }
      draw->AddPolyline(curve.data(), static_cast<int>(curve.size()), IM_COL32(140, 200, 255, 150), 0, 1.5f * scale);
    }
    for (double f : marks_) {
      // Keyframes are placed in frames: marked at the first time the warp reaches them.
      double t = f;
      if (warped) {
        constexpr int kSteps = 512;
        for (int i = 0; i <= kSteps; ++i)
          if (warp(i / double(kSteps)) >= f) {
            t = i / double(kSteps);
            break;
          }
      }
      const float x = x_of(t);
      draw->AddTriangleFilled(ImVec2(x, b.y - 6 * scale), ImVec2(x - 5 * scale, b.y + 3 * scale),
                              ImVec2(x + 5 * scale, b.y + 3 * scale), IM_COL32(255, 190, 60, 255));
      if (ImGui::IsMouseHoveringRect(ImVec2(x - 5 * scale, a.y), ImVec2(x + 5 * scale, b.y + 3 * scale))) {
        ImGui::BeginTooltip();
        ImGui::Text("Keyframe at frame %s", frame_text(f).c_str());
        ImGui::EndTooltip();
      }
    }
  }
  // Second row: go to frame, frame count, speed, loop / ping-pong.
  // "Go to frame" (the thesis's pop-up): shows the current frame unless it is being typed into.
  ImGui::SetNextItemWidth(90 * scale);
  if (!goto_editing_) goto_field_ = frame();
  if (ImGui::InputInt("Go to frame", &goto_field_, 0, 0, ImGuiInputTextFlags_EnterReturnsTrue)) {
    p.playing = false;
    go_to_frame(goto_field_);
  }
  goto_editing_ = ImGui::IsItemActive();
  probe(ctx, "frame/goto");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(90 * scale);
  int frames = n;
  if (ImGui::InputInt("Frames", &frames, 1, 10)) p.frames = std::clamp(frames, 2, 10000);
  probe(ctx, "frame/count");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(110 * scale);
  ImGui::SliderFloat("Speed", &p.speed, 0.1f, 4.0f, "%.2fx", ImGuiSliderFlags_Logarithmic);
  ImGui::SameLine();
  ImGui::Checkbox("Loop", &p.loop);
  probe(ctx, "frame/loop");
  ImGui::SameLine();
  ImGui::Checkbox("Ping-pong", &p.ping_pong);
  probe(ctx, "frame/pingpong");
  ImGui::EndDisabled();
  ImGui::End();
}

// ---- Keyframe editing (thesis 5.5) ----

const SkeletonMorph* FrameView::morph() const {
  return tracks_[0].eval ? tracks_[0].eval->morph.get() : nullptr;
}

void FrameView::select_bone(int bone) {
  const SkeletonMorph* m = morph();
  bone_ = m && bone >= 0 && static_cast<size_t>(bone) < m->bone_count() ? bone : -1;
}

void FrameView::select_vertex(int v) {
  vertex_ = meta_ && v >= 0 && static_cast<size_t>(v) < meta()->n_vertices() ? v : -1;
  vertex_move_ = {0, 0, 0};
}

std::optional<double> FrameView::bone_frame(int bone) const {
  const SkeletonMorph* m = morph();
  if (!m || bone < 0 || static_cast<size_t>(bone) >= m->bone_count()) return std::nullopt;
  std::vector<double> frames;
  mm::bone_frames(*m, tracks_[0].eval->settings, playback_.t, frames);
  return frames[bone];
}

std::span<const QualityPlot> quality_plots() {
  static const QualityPlot plots[] = {
      {"##volume", "Volume kept", "%.3g", "%", 100,
       "The volume the mesh encloses, in percent of the linear blend of the source's and the target's volume at "
       "that time: 100% at the ends. A good morph stays near 100%; a dip means the shape shrinks or flattens "
       "(report.json warns below 70%)."},
      {"##area", "Area", "%.4g", " units^2", 1,
       "The surface area, in square units of the mesh files. It should move smoothly between the ends."},
      {"##edges", "Edge-length deviation", "%.3g", "%", 100,
       "How far edge lengths stray from the linear blend of each edge's source and target length: the mean over "
       "edges of |l(t) - L(t)| / L(t), in percent. 0% at the ends; a bump is stretching or squashing."},
      {"##flips", "Facing away", "%.0f", " triangles", 1,
       "Triangles whose normal points away from both their source and their target normal (more than 90 degrees "
       "from each), a count of triangles. A triangle turning from one end to the other never counts, so any is a "
       "tangle near that time; 0 throughout is what a good morph shows."},
      {"##folds", "Folds", "%.0f", " edges", 1,
       "Edges whose two triangles are more than 150 degrees apart although at both ends they are within 90 "
       "degrees: creases that neither input has, a count of edges. 0 throughout is what a good morph shows."},
  };
  return plots;
}

double FrameView::frame_number(double f) const {
  return f * (std::max(2, playback_.frames) - 1);
}

double FrameView::fraction_of_frame(double number) const {
  return number / (std::max(2, playback_.frames) - 1);
}

std::string FrameView::frame_text(double f) const {
  const double n = frame_number(f);
  char text[32];
  if (std::abs(n - std::round(n)) < 1e-6)
    std::snprintf(text, sizeof text, "%.0f", std::round(n));
  else
    std::snprintf(text, sizeof text, "%.2f", n);
  return text;
}

double FrameView::time_of_frame(double f) const {
  const TimeWarp& warp = project_settings_.time_warp;
  if (!settings_valid_ || warp.identity()) return std::clamp(f, 0.0, 1.0);
  constexpr int kSteps = 512;
  for (int i = 0; i <= kSteps; ++i)
    if (warp(i / double(kSteps)) >= f) return i / double(kSteps);
  return 1;
}

namespace {

// Commands run as one undo step (retiming a keyframe: remove it, set it at the new frame).
class CommandSequence : public Command {
 public:
  CommandSequence(std::string name, std::vector<std::unique_ptr<Command>> parts)
      : name_(std::move(name)), parts_(std::move(parts)) {}
  std::string name() const override { return name_; }
  void apply(Document& doc) override {
    size_t done = 0;
    try {
      for (; done < parts_.size(); ++done) parts_[done]->apply(doc);
    } catch (...) {
      while (done > 0) parts_[--done]->revert(doc);
      throw;
    }
  }
  void revert(Document& doc) override {
    for (size_t i = parts_.size(); i > 0; --i) parts_[i - 1]->revert(doc);
  }

 private:
  std::string name_;
  std::vector<std::unique_ptr<Command>> parts_;
};

// The meta-bone that drives a meta-vertex: the meta-component of a triangle around it.
int home_bone(const MetaMesh& m, int v) {
  for (auto f : m.mesh.vf_range(m.mesh.vertex_handle(v))) return m.face_component[f.idx()];
  return -1;
}

bool numeric(FrameContext& ctx, const char* label, double* value, const std::string& name, const char* format = "%.4f",
             float width = 0) {
  ImGui::SetNextItemWidth(width > 0 ? width : (ImGui::GetContentRegionAvail().x - 2 * ImGui::GetStyle().ItemSpacing.x) / 3);
  const bool changed = ImGui::InputDouble(label, value, 0, 0, format);
  probe(ctx, name);
  return changed;
}

void numeric3(FrameContext& ctx, const char* id, std::array<double, 3>& v, const std::string& name) {
  ImGui::PushID(id);
  const char* axes[] = {"x", "y", "z"};
  const float width = (ImGui::GetContentRegionAvail().x - 2 * ImGui::GetStyle().ItemSpacing.x) / 3;
  for (int i = 0; i < 3; ++i) {
    if (i) ImGui::SameLine();
    numeric(ctx, cat("##", axes[i]).c_str(), &v[i], cat(name, "/", axes[i]), "%.4f", width);
  }
  ImGui::PopID();
}

}  // namespace

std::optional<BoneKeyframe> FrameView::gizmo_keyframe(const glm::dvec2& vp) const {
  const SkeletonMorph* m = morph();
  const std::optional<double> f = bone_frame(bone_);
  glm::dvec3 world, along;
  glm::dvec2 c;
  if (!m || !f || gizmo_ < 1 || gizmo_ > 3 || gizmo_to_ == gizmo_from_ || !gizmo_centre(world, c, along)) return std::nullopt;
  if (gizmo_ == 1) {
    const glm::dvec2 u = gizmo_from_ - c, v = gizmo_to_ - c;
    // Screen y runs down: a positive angle here turns clockwise as seen, about the axis to the eye.
    const double angle = -std::atan2(u.x * v.y - u.y * v.x, glm::dot(u, v));
    const Eigen::Vector3d axis = to_eigen(glm::normalize(camera_.eye() - world));
    return bone_key(bone_, *f, Eigen::Quaterniond(Eigen::AngleAxisd(angle, axis)), Eigen::Vector3d::Zero());
  }
  const glm::dvec3 offset = camera_.drag_offset(world, gizmo_from_, gizmo_to_, vp);
  return bone_key(bone_, *f, Eigen::Quaterniond::Identity(), to_eigen(gizmo_ == 2 ? offset : along * glm::dot(offset, along)));
}

BoneKeyframe FrameView::bone_key(int bone, double f, const Eigen::Quaterniond& turn, const Eigen::Vector3d& move) const {
  const SkeletonMorph& m = *morph();
  BoneKeyframe key = m.pose_key(bone, f);
  if (turn.angularDistance(Eigen::Quaterniond::Identity()) > 1e-12) key.rotation = m.rotate_key(bone, f, turn).rotation;
  if (move.norm() > 0) key.translation = m.move_key(bone, f, move).translation;
  return key;
}

void FrameView::update_gizmo_preview(const glm::dvec2& vp) {
  if (gizmo_to_ == preview_to_) return;
  preview_to_ = gizmo_to_;
  gizmo_preview_.clear();
  const SkeletonMorph* m = morph();
  if (!m) return;
  try {
    const std::optional<BoneKeyframe> key = gizmo_keyframe(vp);
    if (!key) return;
    // The project's keyframes with this one set (as SetBoneKeyframeCommand would), posed now.
    KeyframeSpec keys = keyframes_;
    if (auto i = find_bone_keyframe(keys, key->bone, key->frame))
      keys.bones[*i] = *key;
    else
      keys.bones.push_back(*key);
    auto preview = std::make_shared<const SkeletonMorph>(m->with_keyframes(keys));
    std::vector<double> frames;
    mm::bone_frames(*preview, tracks_[0].eval->settings, playback_.t, frames);
    SkeletonPose pose;
    preview->pose(frames, pose);
    for (const auto& b : pose.bones) gizmo_preview_.push_back(b.points);
    preview_morph_ = std::move(preview);  // the mesh follows on the worker
    previewed_ = true;
  } catch (const Error&) {
    gizmo_preview_.clear();  // the release reports it
  }
}

void FrameView::draw_gizmo_preview(FrameContext& ctx) {
  if (gizmo_preview_.empty()) return;
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const glm::dvec2 vp(std::max(viewport_.size().x, 1.0f), std::max(viewport_.size().y, 1.0f));
  const ImVec2 o(viewport_.min.x, viewport_.min.y);
  for (const auto& bone : gizmo_preview_) {
    std::optional<ImVec2> last;
    for (const auto& p : bone) {
      const auto s = camera_.project(to_glm(p), vp);
      if (!s) {
        last.reset();
        continue;
      }
      const ImVec2 at(o.x + static_cast<float>(s->x), o.y + static_cast<float>(s->y));
      if (last) draw->AddLine(*last, at, IM_COL32(255, 230, 120, 230), 2.5f * ctx.ui_scale);
      draw->AddCircleFilled(at, 3.0f * ctx.ui_scale, IM_COL32(255, 230, 120, 230));
      last = at;
    }
  }
}

void FrameView::key_bone(FrameContext& ctx, int bone, const Eigen::Quaterniond& turn, const Eigen::Vector3d& move) {
  const SkeletonMorph* m = morph();
  const std::optional<double> f = bone_frame(bone);
  if (!m || !f) return;
  try {
    ctx.push(Action::execute(std::make_unique<SetBoneKeyframeCommand>(bone_key(bone, *f, turn, move))));
  } catch (const Error& e) {
    ctx.error(cat("Keyframe: ", e.what()));
  }
}

void FrameView::key_vertex(FrameContext& ctx, int v, const Eigen::Vector3d& position) {
  if (!meta_ || v < 0 || static_cast<size_t>(v) >= meta()->n_vertices()) return;
  const MetaMesh& m = *meta();
  VertexKeyframe key;
  // Named by an original vertex the meta-vertex coincides with (the evaluator resolves it back).
  if (m.source_vertex[v] >= 0) {
    key.side = Side::kSource;
    key.vertex = m.source_vertex[v];
  } else if (m.target_vertex[v] >= 0) {
    key.side = Side::kTarget;
    key.vertex = m.target_vertex[v];
  } else {
    ctx.error("Keyframe: this meta-vertex coincides with no vertex of the source or target mesh; pick another");
    return;
  }
  const std::optional<double> f = bone_frame(home_bone(m, v));
  if (!f || !(*f > 0 && *f < 1)) {
    ctx.error("Keyframe: keyframes lie strictly between frames 0 and 1; scrub to an intermediate frame");
    return;
  }
  key.frame = *f;
  key.position = position;
  ctx.push(Action::execute(std::make_unique<SetVertexKeyframeCommand>(key)));
}

void FrameView::pick(const glm::dvec2& local) {
  const auto& pos = shown_positions();
  if (!meta_ || pos.empty()) return;
  const glm::dvec2 vp(std::max(track_rect(0).size().x, 1.0f), std::max(track_rect(0).size().y, 1.0f));
  const glm::dvec3 eye = camera_.eye();
  int best = -1;
  double best_d = 12.0 * 12.0, best_depth = 0;
  for (size_t i = 0; i < pos.size(); ++i) {
    const auto s = camera_.project(to_glm(pos[i]), vp);
    if (!s) continue;
    const glm::dvec2 d = *s - local;
    const double d2 = glm::dot(d, d);
    const double depth = glm::distance(eye, to_glm(pos[i]));
    // Nearest on screen; among those within a few pixels, the one nearest the eye.
    if (d2 < best_d - 9 || (d2 < best_d + 9 && best >= 0 && depth < best_depth)) {
      best = static_cast<int>(i);
      best_d = std::min(best_d, d2);
      best_depth = depth;
    }
  }
  if (best < 0) return;
  select_vertex(best);
  select_bone(home_bone(*meta(), best));
}

bool FrameView::gizmo_centre(glm::dvec3& world, glm::dvec2& screen, glm::dvec3& along) const {
  const SkeletonMorph* m = morph();
  if (!m || bone_ < 0 || compare_) return false;
  std::vector<double> frames;
  mm::bone_frames(*m, tracks_[0].eval->settings, playback_.t, frames);
  SkeletonPose pose;
  m->pose(frames, pose);
  const BonePose& b = pose.bones[bone_];
  if (b.points.empty()) return false;
  world = to_glm(b.points.front());
  along = b.frames.empty() ? glm::dvec3(1, 0, 0) : glm::dvec3(b.frames.front()(0, 0), b.frames.front()(1, 0), b.frames.front()(2, 0));
  const glm::dvec2 vp(std::max(viewport_.size().x, 1.0f), std::max(viewport_.size().y, 1.0f));
  const auto s = camera_.project(world, vp);
  if (!s) return false;
  screen = *s;
  return true;
}

// The gizmo over the selected meta-bone's first skeletal vertex: a ring (drag along it to turn the
// bone about the view axis), the centre (drag to move it in the view plane) and an arrow along the
// bone (drag to move it along itself). The keyframe is set when the drag ends.
bool FrameView::vertex_handle(glm::dvec2& screen) const {
  const MetaMesh* m = meta();
  if (!m || compare_ || vertex_ < 0 || static_cast<size_t>(vertex_) >= shown_positions().size()) return false;
  if (m->source_vertex[vertex_] < 0 && m->target_vertex[vertex_] < 0) return false;
  const std::optional<double> f = bone_frame(home_bone(*m, vertex_));
  if (!f || !(*f > 0 && *f < 1)) return false;
  const glm::dvec2 vp(std::max(viewport_.size().x, 1.0f), std::max(viewport_.size().y, 1.0f));
  const auto s = camera_.project(to_glm(shown_positions()[vertex_]), vp);
  if (!s) return false;
  screen = *s;
  return true;
}

void FrameView::draw_vertex_handle(FrameContext& ctx) {
  glm::dvec2 c;
  if (!vertex_handle(c)) return;
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const float scale = ctx.ui_scale;
  const ImVec2 o(viewport_.min.x, viewport_.min.y);
  const ImVec2 at(o.x + static_cast<float>(c.x), o.y + static_cast<float>(c.y));
  const ImU32 colour = gizmo_ == 4 ? IM_COL32(255, 230, 120, 255) : IM_COL32(120, 255, 170, 235);
  draw->AddCircle(at, 8 * scale, colour, 24, 2.0f * scale);
  draw->AddCircleFilled(at, 3 * scale, colour);
  if (gizmo_ == 4) {
    const ImVec2 to(at.x + static_cast<float>(gizmo_to_.x - gizmo_from_.x), at.y + static_cast<float>(gizmo_to_.y - gizmo_from_.y));
    draw->AddLine(at, to, IM_COL32(255, 230, 120, 255), 1.5f * scale);
    draw->AddCircleFilled(to, 5 * scale, IM_COL32(255, 230, 120, 255));
  }
}

void FrameView::draw_gizmo(FrameContext& ctx) {
  glm::dvec3 world, along;
  glm::dvec2 c;
  if (!gizmo_centre(world, c, along)) return;
  const std::optional<double> f = bone_frame(bone_);
  if (!f || !(*f > 0 && *f < 1)) return;
  ImDrawList* draw = ImGui::GetWindowDrawList();
  const float scale = ctx.ui_scale;
  const ImVec2 o(viewport_.min.x, viewport_.min.y);
  const ImVec2 centre(o.x + static_cast<float>(c.x), o.y + static_cast<float>(c.y));
  const float radius = 60 * scale;
  const glm::dvec2 vp(std::max(viewport_.size().x, 1.0f), std::max(viewport_.size().y, 1.0f));
  glm::dvec2 tip = c + glm::dvec2(radius * 1.5, 0);
  const double len = std::max(glm::distance(camera_.eye(), world), 1e-9) * 0.2;
  if (const auto s = camera_.project(world + along * len, vp); s && glm::distance(*s, c) > 1) {
    tip = c + glm::normalize(*s - c) * (radius * 1.5);
  }
  const ImU32 ring = gizmo_ == 1 ? IM_COL32(255, 230, 120, 255) : IM_COL32(120, 200, 255, 220);
  draw->AddCircle(centre, radius, ring, 64, 2.5f * scale);
  const ImVec2 tip_at(o.x + static_cast<float>(tip.x), o.y + static_cast<float>(tip.y));
  const ImU32 arrow = gizmo_ == 3 ? IM_COL32(255, 230, 120, 255) : IM_COL32(255, 120, 110, 230);
  draw->AddLine(centre, tip_at, arrow, 2.5f * scale);
  draw->AddCircleFilled(tip_at, 6 * scale, arrow);
  draw->AddCircleFilled(centre, 7 * scale, gizmo_ == 2 ? IM_COL32(255, 230, 120, 255) : IM_COL32(240, 240, 245, 230));
  if (gizmo_ == 1) {
    const ImVec2 a(o.x + static_cast<float>(gizmo_from_.x), o.y + static_cast<float>(gizmo_from_.y));
    const ImVec2 b(o.x + static_cast<float>(gizmo_to_.x), o.y + static_cast<float>(gizmo_to_.y));
    draw->AddLine(centre, a, IM_COL32(255, 230, 120, 120), 1.5f * scale);
    draw->AddLine(centre, b, IM_COL32(255, 230, 120, 255), 1.5f * scale);
  } else if (gizmo_ == 2 || gizmo_ == 3) {
    draw->AddLine(ImVec2(o.x + static_cast<float>(gizmo_from_.x), o.y + static_cast<float>(gizmo_from_.y)),
                  ImVec2(o.x + static_cast<float>(gizmo_to_.x), o.y + static_cast<float>(gizmo_to_.y)),
                  IM_COL32(255, 230, 120, 255), 1.5f * scale);
  }
}

void FrameView::draw_keyframe_tab(FrameContext& ctx) {
  const SkeletonMorph* m = morph();
  if (!ctx.doc || !m) {
    ImGui::TextDisabled(ctx.doc ? "Preparing the frames..." : "Open a project first");
    return;
  }
  const MetaSkeleton& skeleton = m->skeleton();
  if (bone_ >= static_cast<int>(skeleton.bones.size())) bone_ = -1;

  section("Meta-bone");
  ImGui::SetNextItemWidth(-1);
  const std::string current = bone_ >= 0 ? describe(skeleton.bones[bone_].ref) : std::string("(choose, or Ctrl+click the mesh)");
  if (ImGui::BeginCombo("##bone", current.c_str())) {
    for (size_t b = 0; b < skeleton.bones.size(); ++b)
      if (ImGui::Selectable(cat(describe(skeleton.bones[b].ref), "##", b).c_str(), static_cast<int>(b) == bone_))
        select_bone(static_cast<int>(b));
    ImGui::EndCombo();
  }
  probe(ctx, "frame/key/bone");
  const std::optional<double> f = bone_frame(bone_);
  const bool keyable = f && *f > 0 && *f < 1;
  // Always one line here, so that choosing a meta-bone does not move the fields below it.
  if (bone_ < 0)
    ImGui::TextDisabled("No meta-bone chosen");
  else if (keyable)
    ImGui::Text("At frame %s%s", frame_text(*f).c_str(),
                find_bone_keyframe(keyframes_, skeleton.bones[bone_].ref, *f) ? " (keyed)" : "");
  else
    ImGui::TextDisabled("Scrub to an intermediate frame to key it");
  ImGui::BeginDisabled(bone_ < 0 || !keyable);
  ImGui::TextUnformatted("Turn about axis (world), degrees");
  numeric3(ctx, "axis", axis_, "frame/key/axis");
  numeric(ctx, "angle##turn", &angle_, "frame/key/angle", "%.2f");
  ImGui::TextUnformatted("Move by (world)");
  numeric3(ctx, "move", move_, "frame/key/move");
  if (ImGui::Button("Set keyframe")) {
    const Eigen::Vector3d axis(axis_[0], axis_[1], axis_[2]);
    Eigen::Quaterniond turn = Eigen::Quaterniond::Identity();
    if (axis.norm() > 0 && angle_ != 0) turn = Eigen::Quaterniond(Eigen::AngleAxisd(angle_ * M_PI / 180, axis.normalized()));
    key_bone(ctx, bone_, turn, Eigen::Vector3d(move_[0], move_[1], move_[2]));
    angle_ = 0;
    move_ = {0, 0, 0};
  }
  probe(ctx, "frame/key/apply");
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("Keys the bone's pose at this frame, turned and moved by the amounts above (zero: as it is)");
  ImGui::EndDisabled();
  ImGui::PushTextWrapPos(0);
  ImGui::TextDisabled("Or drag the gizmo in the view: the ring turns the bone, the centre moves it, the arrow slides it");
  ImGui::PopTextWrapPos();

  section("Vertex");
  const MetaMesh* mm_ = meta();
  if (vertex_ < 0 || !mm_ || static_cast<size_t>(vertex_) >= shown_positions().size()) {
    ImGui::TextDisabled("Ctrl+click the mesh to pick a vertex");
  } else {
    const Eigen::Vector3d& p = shown_positions()[vertex_];
    const int sv = mm_->source_vertex[vertex_], tv = mm_->target_vertex[vertex_];
    if (sv >= 0)
      ImGui::Text("Source vertex %d", sv);
    else if (tv >= 0)
      ImGui::Text("Target vertex %d", tv);
    else
      ImGui::TextDisabled("Meta-vertex %d (no original vertex: cannot be keyed)", vertex_);
    ImGui::Text("at (%.3f, %.3f, %.3f)", p.x(), p.y(), p.z());
    ImGui::TextDisabled("Drag its green handle in the view, or:");
    ImGui::TextUnformatted("Move by (world)");
    numeric3(ctx, "vmove", vertex_move_, "frame/vkey/move");
    ImGui::BeginDisabled(!keyable && !bone_frame(home_bone(*mm_, vertex_)));
    if (ImGui::Button("Set vertex keyframe")) {
      key_vertex(ctx, vertex_, p + Eigen::Vector3d(vertex_move_[0], vertex_move_[1], vertex_move_[2]));
      vertex_move_ = {0, 0, 0};
    }
    probe(ctx, "frame/vkey/apply");
    ImGui::EndDisabled();
  }
  draw_keyframe_list(ctx);
}

void FrameView::draw_keyframe_list(FrameContext& ctx) {
  section("Keyframes");
  const size_t rows = keyframes_.bones.size() + keyframes_.vertices.size();
  if (rows == 0) {
    ImGui::TextDisabled("None yet");
    return;
  }
  retime_.resize(rows);
  const float w = ImGui::GetContentRegionAvail().x;
  for (size_t i = 0; i < rows; ++i) {
    ImGui::PushID(static_cast<int>(i));
    const bool is_bone = i < keyframes_.bones.size();
    const size_t j = is_bone ? i : i - keyframes_.bones.size();
    const double frame = is_bone ? keyframes_.bones[j].frame : keyframes_.vertices[j].frame;
    const std::string label = is_bone ? cat("bone ", describe(keyframes_.bones[j].bone))
                                      : cat(side_name(keyframes_.vertices[j].side), " vertex ", keyframes_.vertices[j].vertex);
    const bool at = std::abs(time_of_frame(frame) - playback_.t) < 1e-9;
    if (ImGui::Selectable(label.c_str(), at, 0, ImVec2(w * 0.5f, 0))) {
      playback_.playing = false;
      set_time(time_of_frame(frame));
      if (is_bone) {
        const SkeletonMorph* m = morph();
        if (m)
          for (size_t b = 0; b < m->bone_count(); ++b)
            if (m->skeleton().bones[b].ref == keyframes_.bones[j].bone) select_bone(static_cast<int>(b));
      }
    }
    probe(ctx, cat("frame/keys/row/", i));
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("%s at frame %s: click to go there", label.c_str(), frame_text(frame).c_str());
    ImGui::SameLine();
    ImGui::SetNextItemWidth(w * 0.25f);
    // The field holds the frame number; the project keeps the fraction of the morph.
    if (retime_row_ != static_cast<int>(i)) retime_[i] = frame_number(frame);
    if (ImGui::InputDouble("##frame", &retime_[i], 0, 0, "%.6g", ImGuiInputTextFlags_EnterReturnsTrue) &&
        retime_[i] != frame_number(frame)) {
      const double to = fraction_of_frame(retime_[i]);
      std::vector<std::unique_ptr<Command>> parts;
      if (is_bone) {
        BoneKeyframe k = keyframes_.bones[j];
        parts.push_back(std::make_unique<RemoveBoneKeyframeCommand>(k.bone, k.frame));
        k.frame = to;
        parts.push_back(std::make_unique<SetBoneKeyframeCommand>(k));
      } else {
        VertexKeyframe k = keyframes_.vertices[j];
        parts.push_back(std::make_unique<RemoveVertexKeyframeCommand>(k.side, k.vertex, k.frame));
        k.frame = to;
        parts.push_back(std::make_unique<SetVertexKeyframeCommand>(k));
      }
      ctx.push(Action::execute(
          std::make_unique<CommandSequence>(cat("Move the keyframe of ", label, " to frame ", retime_[i]), std::move(parts))));
    }
    probe(ctx, cat("frame/keys/retime/", i));
    if (ImGui::IsItemActive())
      retime_row_ = static_cast<int>(i);
    else if (retime_row_ == static_cast<int>(i))
      retime_row_ = -1;  // shows the project's frame again
    ImGui::SameLine();
    if (ImGui::Button("Delete")) {
      if (is_bone)
        ctx.push(Action::execute(std::make_unique<RemoveBoneKeyframeCommand>(keyframes_.bones[j].bone, frame)));
      else
        ctx.push(Action::execute(std::make_unique<RemoveVertexKeyframeCommand>(keyframes_.vertices[j].side,
                                                                               keyframes_.vertices[j].vertex, frame)));
    }
    probe(ctx, cat("frame/keys/delete/", i));
    ImGui::PopID();
  }
}

// ---- Time warps (thesis 5.5) ----

TimeWarp FrameView::project_warp(int target) const {
  if (target < 0) return project_settings_.time_warp;
  const SkeletonMorph* m = morph();
  if (!m || static_cast<size_t>(target) >= m->bone_count()) return {};
  for (const auto& w : project_settings_.component_time_warps)
    if (w.bone == m->skeleton().bones[target].ref) return w.warp;
  return {};
}

void FrameView::commit_warp(FrameContext& ctx, const TimeWarp& warp) {
  if (!settings_valid_) return;
  try {
    check_time_warp(warp);
  } catch (const Error& e) {
    ctx.error(cat("Time warp: ", e.what()));
    return;
  }
  InterpolationSettings s = project_settings_;
  if (warp_target_ < 0) {
    s.time_warp = warp;
  } else {
    const SkeletonMorph* m = morph();
    if (!m || static_cast<size_t>(warp_target_) >= m->bone_count()) return;
    const BoneRef& ref = m->skeleton().bones[warp_target_].ref;
    auto& list = s.component_time_warps;
    list.erase(std::remove_if(list.begin(), list.end(), [&](const ComponentTimeWarp& w) { return w.bone == ref; }),
               list.end());
    if (!warp.identity()) list.push_back({ref, warp});
  }
  set_method(ctx, s);
}

void FrameView::draw_warp_tab(FrameContext& ctx) {
  const SkeletonMorph* m = morph();
  if (!ctx.doc || !settings_valid_) {
    ImGui::TextDisabled("Open a project first");
    return;
  }
  section("Warp of");
  if (!m) warp_target_ = -1;
  if (m && warp_target_ >= static_cast<int>(m->bone_count())) warp_target_ = -1;
  ImGui::SetNextItemWidth(-1);
  const std::string current = warp_target_ < 0 ? std::string("the whole morph") : describe(m->skeleton().bones[warp_target_].ref);
  if (ImGui::BeginCombo("##warp-target", current.c_str())) {
    if (ImGui::Selectable("the whole morph", warp_target_ < 0)) set_warp_target(-1);
    if (m)
      for (size_t b = 0; b < m->bone_count(); ++b)
        if (ImGui::Selectable(cat("component ", describe(m->skeleton().bones[b].ref), "##", b).c_str(),
                              static_cast<int>(b) == warp_target_))
          set_warp_target(static_cast<int>(b));
    ImGui::EndCombo();
  }
  probe(ctx, "frame/warp/target");
  if (!warp_dirty_) warp_edit_ = project_warp(warp_target_);
  TimeWarp& w = warp_edit_;
  bool active = false;  // a widget of the warp is being dragged or typed into: commit afterwards

  section("Warp f = W(t)");
  const int kind = !w.curve.empty() ? 2 : w.identity() ? 0 : 1;
  if (ImGui::RadioButton("Linear", kind == 0) && kind != 0) {
    w = TimeWarp{};
    warp_dirty_ = true;
  }
  probe(ctx, "frame/warp/linear");
  ImGui::SameLine();
  if (ImGui::RadioButton("Ease in/out", kind == 1) && kind != 1) {
    w = TimeWarp{.ease_in = 0.5, .ease_out = 0.5};
    warp_dirty_ = true;
  }
  probe(ctx, "frame/warp/ease");
  ImGui::SameLine();
  if (ImGui::RadioButton("Curve", kind == 2) && kind != 2) {
    // The current warp sampled at a few points, to edit from.
    const TimeWarp from = w;
    w = TimeWarp{};
    for (double t : {0.0, 0.25, 0.5, 0.75, 1.0}) w.curve.emplace_back(t, std::clamp(from(t), 0.0, 1.0));
    warp_dirty_ = true;
  }
  probe(ctx, "frame/warp/curve");

  if (w.curve.empty() && !w.identity()) {
    float in = static_cast<float>(w.ease_in), out = static_cast<float>(w.ease_out);
    ImGui::SetNextItemWidth(-90 * ctx.ui_scale);
    if (ImGui::SliderFloat("Ease in", &in, 0, 1, "%.2f", ImGuiSliderFlags_AlwaysClamp)) {
      w.ease_in = in;
      warp_dirty_ = true;
    }
    probe(ctx, "frame/warp/ease_in");
    active |= ImGui::IsItemActive();
    ImGui::SetNextItemWidth(-90 * ctx.ui_scale);
    if (ImGui::SliderFloat("Ease out", &out, 0, 1, "%.2f", ImGuiSliderFlags_AlwaysClamp)) {
      w.ease_out = out;
      warp_dirty_ = true;
    }
    probe(ctx, "frame/warp/ease_out");
    active |= ImGui::IsItemActive();
  }

  // The curve widget: t across, f up; the current time marked. With a curve: drag its points (the
  // ends stay at (0, 0) and (1, 1)), double-click to add one, right-click one to remove it.
  const float scale = ctx.ui_scale;
  const float width = ImGui::GetContentRegionAvail().x;
  const ImVec2 size(width, std::min(width, 170 * scale));
  const ImVec2 a = ImGui::GetCursorScreenPos();
  ImGui::InvisibleButton("##warp-canvas", size, ImGuiButtonFlags_MouseButtonLeft | ImGuiButtonFlags_MouseButtonRight);
  probe(ctx, "frame/warp/canvas");
  const float pad = 8 * scale;
  auto to_screen = [&](double t, double f) {
    return ImVec2(a.x + pad + static_cast<float>(t) * (size.x - 2 * pad), a.y + size.y - pad - static_cast<float>(f) * (size.y - 2 * pad));
  };
  const ImGuiIO& io = ImGui::GetIO();
  const double mt = std::clamp((io.MousePos.x - a.x - pad) / (size.x - 2 * pad), 0.0f, 1.0f);
  const double mf = std::clamp((a.y + size.y - pad - io.MousePos.y) / (size.y - 2 * pad), 0.0f, 1.0f);
  auto nearest = [&]() {
    int best = -1;
    float best_d = 9 * scale;
    for (size_t i = 0; i < w.curve.size(); ++i) {
      const ImVec2 p = to_screen(w.curve[i].x(), w.curve[i].y());
      const float d = std::hypot(p.x - io.MousePos.x, p.y - io.MousePos.y);
      if (d < best_d) best_d = d, best = static_cast<int>(i);
    }
    return best;
  };
  if (!w.curve.empty()) {
    if (ImGui::IsItemActivated() && io.MouseClicked[0]) curve_drag_ = nearest();
    if (ImGui::IsItemActive() && curve_drag_ > 0 && curve_drag_ + 1 < static_cast<int>(w.curve.size())) {
      const double lo = w.curve[curve_drag_ - 1].x() + 0.01, hi = w.curve[curve_drag_ + 1].x() - 0.01;
      w.curve[curve_drag_] = Eigen::Vector2d(std::clamp(mt, lo, std::max(lo, hi)), mf);
      warp_dirty_ = true;
    }
    if (!ImGui::IsItemActive()) curve_drag_ = -1;
    if (ImGui::IsItemHovered() && ImGui::IsMouseDoubleClicked(0) && nearest() < 0) {
      auto at = std::lower_bound(w.curve.begin(), w.curve.end(), mt, [](const Eigen::Vector2d& p, double t) { return p.x() < t; });
      if (at != w.curve.begin() && at != w.curve.end() && at->x() - mt > 0.01 && mt - (at - 1)->x() > 0.01) {
        w.curve.insert(at, Eigen::Vector2d(mt, mf));
        warp_dirty_ = true;
      }
    }
    if (ImGui::IsItemHovered() && ImGui::IsMouseClicked(1)) {
      const int i = nearest();
      if (i > 0 && i + 1 < static_cast<int>(w.curve.size())) {
        w.curve.erase(w.curve.begin() + i);
        warp_dirty_ = true;
      }
    }
  }
  active |= ImGui::IsItemActive();
  ImDrawList* draw = ImGui::GetWindowDrawList();
  draw->AddRectFilled(a, ImVec2(a.x + size.x, a.y + size.y), IM_COL32(24, 26, 31, 255), 4 * scale);
  for (int i = 0; i <= 4; ++i) {
    draw->AddLine(to_screen(i / 4.0, 0), to_screen(i / 4.0, 1), IM_COL32(60, 64, 72, 255));
    draw->AddLine(to_screen(0, i / 4.0), to_screen(1, i / 4.0), IM_COL32(60, 64, 72, 255));
  }
  draw->AddLine(to_screen(0, 0), to_screen(1, 1), IM_COL32(90, 96, 108, 255), 1);
  std::vector<ImVec2> line;
  for (int i = 0; i <= 96; ++i) line.push_back(to_screen(i / 96.0, std::clamp(w(i / 96.0), -0.05, 1.05)));
  draw->AddPolyline(line.data(), static_cast<int>(line.size()), IM_COL32(140, 200, 255, 255), 0, 2 * scale);
  for (size_t i = 0; i < w.curve.size(); ++i)
    draw->AddCircleFilled(to_screen(w.curve[i].x(), w.curve[i].y()), 4.5f * scale,
                          static_cast<int>(i) == curve_drag_ ? IM_COL32(255, 230, 120, 255) : IM_COL32(235, 238, 245, 255));
  const ImVec2 now = to_screen(playback_.t, std::clamp(w(playback_.t), 0.0, 1.0));
  draw->AddLine(ImVec2(now.x, a.y + pad), ImVec2(now.x, a.y + size.y - pad), IM_COL32(255, 200, 80, 160), 1);
  draw->AddCircle(now, 5 * scale, IM_COL32(255, 200, 80, 255), 12, 1.5f * scale);
  ImGui::TextDisabled("t = %.3f  ->  frame %s (f = %.3f)", playback_.t, frame_text(w(playback_.t)).c_str(),
                      w(playback_.t));
  if (!w.curve.empty()) ImGui::TextDisabled("Drag points; double-click adds, right-click removes");

  if (warp_dirty_ && !active) {
    warp_dirty_ = false;
    if (!(w == project_warp(warp_target_))) commit_warp(ctx, w);
  }
}

Rect FrameView::track_rect(int k) const {
  if (!compare_) return viewport_;
  const float half = std::floor((viewport_.min.x + viewport_.max.x) / 2);
  return k == 0 ? Rect{viewport_.min, {half - 1, viewport_.max.y}} : Rect{{half + 1, viewport_.min.y}, viewport_.max};
}

void FrameView::render(Renderer& renderer, float pixel_scale) {
  for (int k = 0; k < (compare_ ? kTracks : 1); ++k) render_track(renderer, pixel_scale, k, track_rect(k));
}

void FrameView::render_track(Renderer& renderer, float pixel_scale, int k, const Rect& r) {
  const glm::vec2 size = r.size();
  const PixelRect rect{static_cast<int>(std::lround(r.min.x * pixel_scale)),
                       static_cast<int>(std::lround(r.min.y * pixel_scale)),
                       static_cast<int>(std::lround(size.x * pixel_scale)),
                       static_cast<int>(std::lround(size.y * pixel_scale))};
  if (rect.empty()) return;
  Gpu& g = *gpu_[k];
  const Track& track = tracks_[k];
  std::vector<Overlay> overlays;
  const MeshGpu* mesh = nullptr;
  if (meta_ && track.shown && track.eval && track.shown->positions.size() == meta_->stage.result.meta.n_vertices()) {
    if (g.uploaded != track.shown->serial) {
      g.mesh.upload_corners(track.shown->corners);
      g.bones.upload(track.shown->bones);
      g.joints.upload(track.shown->joints);
      g.uploaded = track.shown->serial;
    }
    const auto& nodes = meta_->stage.global.common.nodes;
    if (!g.slots) {
      g.mesh.upload_face_slots(meta_->stage.result.meta.face_component);
      g.slots = true;
    }
    std::vector<glm::vec4> styles;
    for (size_t i = 0; i < nodes.size(); ++i) {
      glm::vec3 c = palette_colour(static_cast<int>(i));
      if (!nodes[i].source.empty()) {
        if (auto it = colours_.colour[0].find(nodes[i].source[0]); it != colours_.colour[0].end()) c = it->second;
      } else if (!nodes[i].target.empty()) {
        if (auto it = colours_.colour[1].find(nodes[i].target[0]); it != colours_.colour[1].end()) c = it->second;
      }
      const int flags = nodes[i].null() ? MeshGpu::kNull : 0;
      styles.emplace_back(c, static_cast<float>(flags));
    }
    g.mesh.upload_styles(styles);
    if (show_ != FrameShow::kSkeleton) mesh = &g.mesh;
    if (show_ != FrameShow::kMesh) {
      overlays.push_back({&g.bones, false, kBoneColour, 4.0f * pixel_scale, 1.0f});
      overlays.push_back({&g.joints, true, kJointColour, 8.0f * pixel_scale, 1.0f});
    }
  }
  renderer.draw_viewport(rect, camera_, mesh, SurfaceStyle{}, pixel_scale, overlays);
}

}  // namespace mm::gui
