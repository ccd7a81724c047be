// The target mesh's placement in the object view (issue 18, item 1; MeshSpec::placement): "Align to
// the source" runs the automatic alignment (core/align/align.h) on the worker; the turn, scale and
// move fields edit it by hand; Reset puts the target where its file has it. Every change is one
// SetPlacementCommand, so it is undone like any edit. The object view draws the source's edges over
// the target while "Show the source over the target" is on.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include <glm/glm.hpp>

#include "core/align/align.h"
#include "gui/frame.h"

namespace mm::gui {

class PlacementPanel {
 public:
  // A new document (or none): an alignment under way is dropped.
  void document_replaced();
  // The panel's section inside the tools panel.
  void draw(FrameContext& ctx);

  bool aligning() const { return aligning_; }
  // Starts the automatic alignment (the button).
  void align(FrameContext& ctx);
  // What the last alignment found, for the panel (empty before one ran).
  const std::string& result() const { return result_; }
  bool show_source() const { return show_source_; }
  void set_show_source(bool on) { show_source_ = on; }

 private:
  void edit(FrameContext& ctx, const Placement& placement);

  std::uint64_t generation_ = 0;  // bumped by document_replaced: late results are dropped
  bool aligning_ = false;
  std::optional<Alignment> found_;  // delivered by the worker, executed at the next draw
  std::string result_;
  bool show_source_ = false;
  // The fields: turns about x, y and z (degrees, applied in that order), the scale and the move, as
  // shown for `shown_` (refreshed whenever the document's placement changes and no field is held).
  Placement shown_;
  bool fields_valid_ = false;
  glm::vec3 turn_{0}, move_{0};
  float scale_ = 1;
  // The source's bounding-box diagonal (the move field's step), measured once per mesh.
  std::shared_ptr<const TriMesh> size_of_;
  double source_size_ = 1;
};

// The turns about x, then y, then z (degrees) of a rotation, and back.
glm::dvec3 turns_of(const Eigen::Quaterniond& q);
Eigen::Quaterniond rotation_of_turns(const glm::dvec3& degrees);

}  // namespace mm::gui
