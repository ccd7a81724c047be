#include "gui/skeleton_editor.h"

#include <imgui.h>

#include <algorithm>
#include <cmath>

#include "core/base/error.h"
#include "core/interp/stage.h"
#include "core/project/commands.h"
#include "core/project/pipeline.h"
#include "core/skeleton/meta_skeleton.h"
#include "core/skeleton/spec.h"
#include "gui/text.h"
#include "gui/worker.h"

namespace mm::gui {

namespace {

const glm::vec4 kAutomaticBone(0.98f, 0.86f, 0.35f, 1.0f);  // automatic bones: light yellow
const glm::vec4 kSelectedBone(0.35f, 0.95f, 1.0f, 1.0f);    // bones of selected components: cyan
const glm::vec4 kPoseBone(1.0f, 0.55f, 0.2f, 1.0f);         // the skeleton morph at f: orange
constexpr float kOnTop = 0.5f;                               // depth bias: bones stay visible through the mesh

glm::vec3 vec(const Eigen::Vector3d& p) { return glm::vec3(float(p.x()), float(p.y()), float(p.z())); }
Side side_of(int s) { return s == 0 ? Side::kSource : Side::kTarget; }

void add_polyline(const std::vector<Eigen::Vector3d>& points, std::vector<glm::vec3>& lines, std::vector<glm::vec3>& dots) {
  for (size_t i = 0; i + 1 < points.size(); ++i) {
    lines.push_back(vec(points[i]));
    lines.push_back(vec(points[i + 1]));
  }
  for (const auto& p : points) dots.push_back(vec(p));
}

}  // namespace

SkeletonEditor::SkeletonEditor() = default;
SkeletonEditor::~SkeletonEditor() = default;

void SkeletonEditor::reset() {
  result_.reset();
  requested_ = ~std::uint64_t{0};
  ++generation_;
  grab_.reset();
  pose_ = SkeletonPose();
  pose_result_ = nullptr;
  pose_f_ = -1;
  selected_vertex_ = {0, 0};
}

void SkeletonEditor::request(FrameContext& ctx) {
  if (!ctx.doc || !ctx.worker || requested_ == ctx.doc->revision()) return;
  if (!show && !preview) return;  // nothing needs them yet
  const Document& doc = *ctx.doc;
  requested_ = doc.revision();
  // Copies for the worker: the decompositions share their (immutable) meshes.
  struct Input {
    std::uint64_t revision;
    std::array<Decomposition, 2> decompositions;
    Project project;
    std::string file;
    std::shared_ptr<const GlobalStage> global;
    std::string global_error;
  };
  auto input = std::make_shared<Input>(Input{doc.revision(),
                                             {doc.model(Side::kSource).decomposition, doc.model(Side::kTarget).decomposition},
                                             doc.project(),
                                             doc.file().empty() ? std::string("project") : doc.file().filename().string(),
                                             nullptr,
                                             ""});
  try {
    input->global = std::make_shared<const GlobalStage>(compute_global(doc));
  } catch (const Error& e) {
    input->global_error = e.what();
  }
  ctx.worker->submit(
      "skeletons", "Computing the skeletons",
      [this, input, generation = generation_](Worker::Progress&) -> Worker::Finish {
        auto r = std::make_shared<SkeletonResult>();
        r->revision = input->revision;
        const SkeletonSpec spec = skeleton_spec(input->project, input->file);
        for (int s = 0; s < 2; ++s) {
          r->skeletons[s] = compute_skeleton(input->decompositions[s], side_of(s), spec);
          for (ComponentId id : r->skeletons[s].components) {
            const Component* c = input->decompositions[s].find(id);
            r->names[s].push_back(c ? c->name : std::string("?"));
          }
        }
        r->settings = interpolation_settings(input->project, input->file);
        if (input->global) {
          try {
            r->morph = std::make_shared<const SkeletonMorph>(
                build_meta_skeleton(input->decompositions[0], input->decompositions[1], input->global->common, spec),
                keyframe_spec(input->project, input->file), SkeletonMorphOptions{r->settings.translation, r->settings.rotation});
          } catch (const Error& e) {
            r->morph_error = e.what();
          }
        } else {
          r->morph_error = input->global_error;
        }
        return [this, r, generation] {
          if (generation != generation_) return;  // computed for a document no longer shown
          result_ = r;
        };
      },
      [error = ctx.error](const std::string& message) { error(cat("The skeletons could not be computed: ", message)); });
}

const Bone* SkeletonEditor::bone(int side, int index) const {
  if (!result_ || index < 0 || index >= static_cast<int>(result_->skeletons[side].bones.size())) return nullptr;
  return &result_->skeletons[side].bones[index];
}

int SkeletonEditor::bone_of(int side, ComponentId id) const {
  if (!result_) return -1;
  const auto& comps = result_->skeletons[side].components;
  auto it = std::find(comps.begin(), comps.end(), id);
  return it == comps.end() ? -1 : static_cast<int>(it - comps.begin());
}

void SkeletonEditor::advance(double dt) {
  if (!play || !preview) return;
  f += dt / 3.0;  // the whole morph in three seconds
  if (f > 1) f -= std::floor(f);
}

void SkeletonEditor::update_pose() {
  if (!result_ || !result_->morph) {
    pose_ = SkeletonPose();
    pose_result_ = nullptr;
    return;
  }
  if (pose_result_ == result_.get() && pose_f_ == f) return;
  std::vector<double> frames;
  bone_frames(*result_->morph, result_->settings, f, frames);
  result_->morph->pose(frames, pose_);
  pose_result_ = result_.get();
  pose_f_ = f;
}

std::vector<Eigen::Vector3d> SkeletonEditor::preview_extent(int samples) const {
  std::vector<Eigen::Vector3d> out;
  if (!result_ || !result_->morph) return out;
  SkeletonPose pose;
  std::vector<double> frames;
  for (int i = 0; i < samples; ++i) {
    bone_frames(*result_->morph, result_->settings, samples > 1 ? i / double(samples - 1) : 0.0, frames);
    result_->morph->pose(frames, pose);
    for (const auto& b : pose.bones) out.insert(out.end(), b.points.begin(), b.points.end());
  }
  return out;
}

void SkeletonEditor::draw_panel(FrameContext& ctx, const std::array<std::vector<ComponentId>, 2>& selection) {
  auto probe = [&](const char* name) {
    if (ctx.probes)
      (*ctx.probes)[name] = Rect{{ImGui::GetItemRectMin().x, ImGui::GetItemRectMin().y},
                                 {ImGui::GetItemRectMax().x, ImGui::GetItemRectMax().y}};
  };
  ImGui::Checkbox("Show bones", &show);
  probe("skeletons/show");
  ImGui::SameLine();
  ImGui::Checkbox("Preview morph", &preview);
  probe("skeletons/preview");
  if (preview) {
    ImGui::Checkbox("Play", &play);
    ImGui::SameLine();
    float value = static_cast<float>(f);
    ImGui::SetNextItemWidth(-1);
    if (ImGui::SliderFloat("##f", &value, 0.0f, 1.0f, "f = %.2f")) {
      f = value;
      play = false;
    }
  }
  if (!show && !preview) {
    ImGui::TextWrapped("Tick Show bones to see and edit each component's bone, or Preview morph to play the skeleton morph.");
    return;
  }
  request(ctx);
  if (!result_) {
    ImGui::TextDisabled(ctx.worker && ctx.worker->busy("skeletons") ? "Computing the skeletons..." : "No skeletons yet.");
    return;
  }
  if (preview && !result_->morph)
    ImGui::TextWrapped("No skeleton morph: %s", result_->morph_error.empty() ? "the correspondence is incomplete"
                                                                             : result_->morph_error.c_str());
  if (preview && result_->morph) {
    ImGui::TextDisabled("%s; the source view shows the morph at f.",
                        count(static_cast<long long>(result_->morph->bone_count()), "meta-bone").c_str());
    for (const auto& w : result_->morph->warnings()) ImGui::TextWrapped("%s", w.c_str());
  }
  for (const auto& w : result_->skeletons[0].warnings) ImGui::TextWrapped("%s", w.c_str());
  for (const auto& w : result_->skeletons[1].warnings) ImGui::TextWrapped("%s", w.c_str());

  // The bone of the first selected component of each side.
  bool any = false;
  for (int s = 0; s < 2; ++s) {
    if (selection[s].empty()) continue;
    const int b = bone_of(s, selection[s].front());
    const Bone* bn = bone(s, b);
    if (!bn) continue;
    any = true;
    ImGui::PushID(s);
    const std::string& name = result_->names[s][b];
    const Side side = side_of(s);
    ImGui::Spacing();
    ImGui::Text("%s", cat(s == 0 ? "Source" : "Target", " bone of `", name, "`",
                          result_->skeletons[s].automatic[b] ? " (automatic)" : " (drawn)")
                          .c_str());
    ImGui::Separator();
    int& k = selected_vertex_[s];
    k = std::clamp(k, 0, static_cast<int>(bn->points.size()) - 1);
    ImGui::SetNextItemWidth(90 * ctx.ui_scale);
    if (ImGui::InputInt("vertex", &k)) k = std::clamp(k, 0, static_cast<int>(bn->points.size()) - 1);
    ImGui::SameLine();
    ImGui::TextDisabled("of %zu", bn->points.size());
    const Eigen::Vector3d p = bn->points[k];
    if (!ImGui::IsAnyItemActive()) typed_[s] = {float(p.x()), float(p.y()), float(p.z())};
    ImGui::SetNextItemWidth(-1);
    if (ImGui::InputFloat3("##position", typed_[s].data(), "%.3f", ImGuiInputTextFlags_EnterReturnsTrue))
      ctx.push(Action::execute(std::make_unique<EditBoneCommand>(
          side, name, MoveSkeletalVertex{static_cast<size_t>(k), Eigen::Vector3d(typed_[s][0], typed_[s][1], typed_[s][2])})));
    if (ImGui::Button("Insert after")) {
      const size_t n = bn->points.size();
      const Eigen::Vector3d q = static_cast<size_t>(k) + 1 < n
                                    ? Eigen::Vector3d((bn->points[k] + bn->points[k + 1]) / 2)
                                    : Eigen::Vector3d(bn->points[k] + (bn->points[k] - bn->points[k - 1]) / 2);
      ctx.push(Action::execute(std::make_unique<EditBoneCommand>(side, name, InsertSkeletalVertex{static_cast<size_t>(k) + 1, q})));
      ++k;
    }
    ImGui::SameLine();
    ImGui::BeginDisabled(bn->points.size() <= 2);
    if (ImGui::Button("Delete")) ctx.push(Action::execute(std::make_unique<EditBoneCommand>(side, name, DeleteSkeletalVertex{static_cast<size_t>(k)})));
    ImGui::EndDisabled();
    ImGui::SameLine();
    if (ImGui::Button("Reverse")) ctx.push(Action::execute(std::make_unique<EditBoneCommand>(side, name, ReverseBone{})));
    ImGui::SameLine();
    ImGui::BeginDisabled(result_->skeletons[s].automatic[b] != 0);
    if (ImGui::Button("Reset")) ctx.push(Action::execute(std::make_unique<ResetBoneCommand>(side, name)));
    ImGui::EndDisabled();
    ImGui::PopID();
  }
  if (!any) ImGui::TextWrapped("Select a component to edit its bone, or drag a skeletal vertex in the view.");
}

std::optional<std::pair<int, int>> SkeletonEditor::vertex_at(int side, const glm::dvec2& local, const ArcballCamera& camera,
                                                             const glm::dvec2& viewport, float ui_scale) const {
  if (!result_ || !show || hides_mesh(side)) return std::nullopt;
  std::optional<std::pair<int, int>> best;
  double best_d = 9.0 * ui_scale;
  const auto& bones = result_->skeletons[side].bones;
  for (size_t b = 0; b < bones.size(); ++b)
    for (size_t i = 0; i < bones[b].points.size(); ++i) {
      const auto& p = bones[b].points[i];
      auto q = camera.project(glm::dvec3(p.x(), p.y(), p.z()), viewport);
      if (!q) continue;
      const double d = glm::length(*q - local);
      if (d < best_d) best_d = d, best = std::make_pair(static_cast<int>(b), static_cast<int>(i));
    }
  return best;
}

bool SkeletonEditor::press(int side, const glm::dvec2& local, const ArcballCamera& camera, const glm::dvec2& viewport,
                           float ui_scale) {
  auto hit = vertex_at(side, local, camera, viewport, ui_scale);
  if (!hit) return false;
  grab_ = Grab{side, hit->first, hit->second, result_->skeletons[side].bones[hit->first].points[hit->second]};
  selected_vertex_[side] = hit->second;
  return true;
}

void SkeletonEditor::drag(int side, const glm::dvec2& local, const ArcballCamera& camera, const glm::dvec2& viewport) {
  if (!grab_ || grab_->side != side || !result_) return;
  const Eigen::Vector3d& start = result_->skeletons[side].bones[grab_->bone].points[grab_->vertex];
  // The mouse ray meets the plane through the vertex that faces the camera.
  const glm::dvec3 a = camera.unproject(local, 0.0, viewport), b = camera.unproject(local, 1.0, viewport);
  const glm::dvec3 s(start.x(), start.y(), start.z());
  glm::dvec3 normal = s - camera.eye();
  if (glm::length(normal) < 1e-12) return;
  normal = glm::normalize(normal);
  const glm::dvec3 dir = b - a;
  const double denom = glm::dot(dir, normal);
  if (std::abs(denom) < 1e-12) return;
  const glm::dvec3 hit = a + dir * (glm::dot(s - a, normal) / denom);
  grab_->position = Eigen::Vector3d(hit.x, hit.y, hit.z);
}

void SkeletonEditor::release(FrameContext& ctx) {
  if (!grab_ || !result_) {
    grab_.reset();
    return;
  }
  const Grab g = *grab_;
  grab_.reset();
  if ((g.position - result_->skeletons[g.side].bones[g.bone].points[g.vertex]).norm() == 0) return;  // a click
  ctx.push(Action::execute(std::make_unique<EditBoneCommand>(side_of(g.side), result_->names[g.side][g.bone],
                                                             MoveSkeletalVertex{static_cast<size_t>(g.vertex), g.position})));
}

void SkeletonEditor::overlays(int side, float pixel_scale, const std::vector<ComponentId>& selection, std::vector<Overlay>& out) {
  if (!result_) return;
  if (hides_mesh(side)) {
    update_pose();
    std::vector<glm::vec3> lines, dots;
    for (const auto& b : pose_.bones) add_polyline(b.points, lines, dots);
    pose_lines_.upload(lines);
    pose_dots_.upload(dots);
    out.push_back({&pose_lines_, false, kPoseBone, 4.0f * pixel_scale, kOnTop});
    out.push_back({&pose_dots_, true, kPoseBone, 9.0f * pixel_scale, kOnTop});
    return;
  }
  if (!show) return;
  std::vector<glm::vec3> lines, dots, hl, hd;
  const auto& sk = result_->skeletons[side];
  for (size_t b = 0; b < sk.bones.size(); ++b) {
    std::vector<Eigen::Vector3d> points = sk.bones[b].points;
    if (grab_ && grab_->side == side && grab_->bone == static_cast<int>(b)) points[grab_->vertex] = grab_->position;
    const bool selected = std::find(selection.begin(), selection.end(), sk.components[b]) != selection.end();
    add_polyline(points, selected ? hl : lines, selected ? hd : dots);
  }
  lines_[side].upload(lines);
  dots_[side].upload(dots);
  highlight_lines_[side].upload(hl);
  highlight_dots_[side].upload(hd);
  out.push_back({&lines_[side], false, kAutomaticBone, 3.0f * pixel_scale, kOnTop});
  out.push_back({&dots_[side], true, kAutomaticBone, 8.0f * pixel_scale, kOnTop});
  out.push_back({&highlight_lines_[side], false, kSelectedBone, 3.5f * pixel_scale, kOnTop});
  out.push_back({&highlight_dots_[side], true, kSelectedBone, 9.0f * pixel_scale, kOnTop});
}

}  // namespace mm::gui
