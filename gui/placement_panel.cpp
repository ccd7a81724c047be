#include "gui/placement_panel.h"

#include <imgui.h>

#include <cmath>
#include <memory>

#include "core/base/error.h"
#include "core/project/commands.h"
#include "gui/text.h"
#include "gui/widgets.h"
#include "gui/worker.h"

namespace mm::gui {

using namespace widgets;

namespace {

constexpr double kDegrees = 180 / M_PI;

std::string describe_placement(const Placement& p) {
  if (p.is_identity()) return "As in its file.";
  const double angle = Eigen::AngleAxisd(p.rotation.normalized()).angle() * kDegrees;
  const auto& t = p.translation;
  return cat("Turned by ", format_fixed(angle, 1), " degrees, scaled by ", format_fixed(p.scale, 3), ", moved by (",
             format_fixed(t.x(), 3), ", ", format_fixed(t.y(), 3), ", ", format_fixed(t.z(), 3), ").");
}

}  // namespace

glm::dvec3 turns_of(const Eigen::Quaterniond& q) {
  // R = Rz * Ry * Rx: x first, then y, then z (Eigen's eulerAngles(2, 1, 0) gives z, y, x).
  const Eigen::Vector3d zyx = q.normalized().toRotationMatrix().eulerAngles(2, 1, 0);
  glm::dvec3 out(zyx.z(), zyx.y(), zyx.x());
  out *= kDegrees;
  // eulerAngles puts the first angle in [0, pi]; prefer the small ones a user typed.
  for (int k = 0; k < 3; ++k)
    if (out[k] > 180) out[k] -= 360;
  return out;
}

Eigen::Quaterniond rotation_of_turns(const glm::dvec3& d) {
  return (Eigen::AngleAxisd(d.z / kDegrees, Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(d.y / kDegrees, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(d.x / kDegrees, Eigen::Vector3d::UnitX()))
      .normalized();
}

void PlacementPanel::document_replaced() {
  ++generation_;
  aligning_ = false;
  found_.reset();
  result_.clear();
  fields_valid_ = false;
}

void PlacementPanel::edit(FrameContext& ctx, const Placement& placement) {
  // The fields show the document's placement again from the next frame: the new one, or the old
  // one if the command is refused (its reason goes to the status bar).
  fields_valid_ = false;
  if (placement == ctx.doc->project().target.placement) return;
  ctx.push(Action::execute(std::make_unique<SetPlacementCommand>(Side::kTarget, placement, "Place")));
}

void PlacementPanel::align(FrameContext& ctx) {
  if (!ctx.doc || aligning_) return;
  aligning_ = true;
  std::shared_ptr<const TriMesh> source = ctx.doc->model(Side::kSource).loaded.mesh;
  std::shared_ptr<const TriMesh> target = ctx.doc->model(Side::kTarget).loaded.mesh;
  const Placement now = ctx.doc->model(Side::kTarget).placement;
  const std::vector<Landmark> landmarks = vertex_landmarks(*ctx.doc);
  ctx.worker->submit(
      "placement", "Aligning the target onto the source",
      [this, source, target, now, landmarks, generation = generation_](Worker::Progress&) -> Worker::Finish {
        // The document's meshes are never changed in place (set_placement makes a new one).
        const Alignment a = align_meshes(*source, *target, now, {}, landmarks);
        return [this, a, generation] {
          if (generation != generation_) return;
          aligning_ = false;
          found_ = a;
        };
      },
      [this, generation = generation_, error = ctx.error](const std::string& message) {
        if (generation != generation_) return;
        aligning_ = false;
        error(cat("Aligning failed: ", message));
      });
}

void PlacementPanel::draw(FrameContext& ctx) {
  if (!ctx.doc) return;
  const Placement& placement = ctx.doc->project().target.placement;
  if (found_) {
    const Alignment a = *found_;
    found_.reset();
    const std::string apart = cat("the surfaces are ", format_fixed(100 * a.distance_after, 2),
                                  " % of the source's size apart on average (", format_fixed(100 * a.distance_before, 2),
                                  " % as the files lie).");
    result_ = a.landmarks ? cat("Fitted to your ", a.landmarks, " feature-vertex pairs: ", apart) : cat("Aligned: ", apart);
    if (a.placement == placement) {
      ctx.message("The target is aligned onto the source already.");
    } else {
      auto message = ctx.message;
      const std::string text = cat("Aligned the target onto the source: turned by ", format_fixed(a.rotation_degrees, 1),
                                   " degrees, scaled by ", format_fixed(a.placement.scale, 3),
                                   ". Undo (Ctrl+Z) puts it back.");
      ctx.push(Action::execute(std::make_unique<SetPlacementCommand>(Side::kTarget, a.placement, "Align"),
                               [message, text](const Command&) { message(text); }));
    }
  }
  const bool held = ImGui::IsAnyItemActive();
  if (!fields_valid_ || (!(shown_ == placement) && !held)) {
    shown_ = placement;
    const glm::dvec3 turns = turns_of(placement.rotation);
    turn_ = glm::vec3(turns);
    scale_ = static_cast<float>(placement.scale);
    move_ = glm::vec3(placement.translation.x(), placement.translation.y(), placement.translation.z());
    fields_valid_ = true;
  }

  section("Target placement");
  help(describe_placement(placement));
  ImGui::BeginDisabled(aligning_);
  if (ImGui::Button(aligning_ ? "Aligning..." : "Align to the source")) align(ctx);
  probe(ctx, "placement/align");
  ImGui::EndDisabled();
  if (ImGui::IsItemHovered(ImGuiHoveredFlags_AllowWhenDisabled))
    ImGui::SetTooltip(
        "Turn, scale and move the target onto the source (principal axes and ICP, or your feature-vertex pairs "
        "when there are three or more); undoable");
  ImGui::SameLine();
  ImGui::BeginDisabled(placement.is_identity());
  if (ImGui::Button("Reset")) {
    ctx.push(Action::execute(std::make_unique<SetPlacementCommand>(Side::kTarget, Placement{}, "Reset the placement of")));
  }
  probe(ctx, "placement/reset");
  ImGui::EndDisabled();
  if (!result_.empty()) help(result_);

  // Typed or dragged values become one command when the field is let go; the other parts stay
  // exactly as the document has them.
  ImGui::PushItemWidth(-ImGui::GetFontSize() * 3.5f);
  ImGui::DragFloat3("turn", &turn_.x, 0.5f, -360, 360, "%.1f");
  probe(ctx, "placement/turn");
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("Turns in degrees about x, then y, then z");
  if (ImGui::IsItemDeactivatedAfterEdit()) {
    Placement p = placement;
    p.rotation = rotation_of_turns(glm::dvec3(turn_));
    edit(ctx, p);
  }
  ImGui::DragFloat("scale", &scale_, 0.005f * std::max(scale_, 1e-6f), 1e-6f, 1e6f, "%.4g", ImGuiSliderFlags_Logarithmic);
  probe(ctx, "placement/scale");
  if (ImGui::IsItemDeactivatedAfterEdit()) {
    if (scale_ > 0) {
      Placement p = placement;
      p.scale = scale_;
      edit(ctx, p);
    } else {
      fields_valid_ = false;  // back to the document's: a scale must be positive
    }
  }
  // Moves in steps of a thousandth of the source's size per pixel dragged.
  const auto& source = ctx.doc->model(Side::kSource).loaded.mesh;
  if (size_of_ != source) {
    size_of_ = source;
    source_size_ = std::max(bounding_box_diagonal(*source), 1e-12);
  }
  ImGui::DragFloat3("move", &move_.x, static_cast<float>(source_size_ * 1e-3), 0, 0, "%.4g");
  probe(ctx, "placement/move");
  if (ImGui::IsItemDeactivatedAfterEdit()) {
    Placement p = placement;
    p.translation = Eigen::Vector3d(move_.x, move_.y, move_.z);
    edit(ctx, p);
  }
  ImGui::PopItemWidth();
  ImGui::Checkbox("Overlay the source", &show_source_);
  probe(ctx, "placement/show-source");
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("Draw the source's edges over the target, to judge the placement");
}

}  // namespace mm::gui
