// What the views get for one frame: the document to read, the queue where they put their requests
// (applied by the App at one point per frame, after the UI is built: STYLE.md §6), the worker, the
// clock and the status line.
#pragma once

#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <glm/glm.hpp>

#include "core/project/document.h"

namespace mm::gui {

class Worker;
class Renderer;

struct Rect {
  glm::vec2 min{0, 0}, max{0, 0};  // logical window pixels
  glm::vec2 size() const { return max - min; }
  glm::vec2 centre() const { return (min + max) * 0.5f; }
  bool contains(const glm::vec2& p) const { return p.x >= min.x && p.y >= min.y && p.x < max.x && p.y < max.y; }
};

// A request from the UI. Commands change the project; the others act on the document as a whole.
struct Action {
  enum class Kind { kExecute, kUndo, kRedo };
  Kind kind = Kind::kExecute;
  std::unique_ptr<Command> command;
  // Runs after the command was applied (on the UI thread, at the apply point), e.g. to select the
  // components it made. Not run when the command is refused.
  std::function<void(const Command&)> on_done;

  static Action execute(std::unique_ptr<Command> c, std::function<void(const Command&)> done = {}) {
    Action a;
    a.command = std::move(c);
    a.on_done = std::move(done);
    return a;
  }
  static Action undo() {
    Action a;
    a.kind = Kind::kUndo;
    return a;
  }
  static Action redo() {
    Action a;
    a.kind = Kind::kRedo;
    return a;
  }
};

// A note kept beside the undo history, shown while its command is done (the constraints a merge
// removed): `depth` is Document::history_size() right after the command ran.
struct HistoryNote {
  size_t depth = 0;
  std::string text;
};

struct FrameContext {
  const Document* doc = nullptr;  // nullptr while no project is open
  std::vector<Action>* actions = nullptr;
  Worker* worker = nullptr;
  Renderer* renderer = nullptr;
  double time = 0;        // seconds since start (the fixed clock in tests)
  float ui_scale = 1;     // font and spacing scale (HiDPI)
  float pixel_scale = 1;  // framebuffer pixels per logical pixel
  const std::vector<HistoryNote>* notes = nullptr;
  std::function<void(const std::string&)> message, error;
  // Widget rectangles by name, recorded for tests and documentation (App::widget_rect).
  std::map<std::string, Rect>* probes = nullptr;

  void push(Action a) const { actions->push_back(std::move(a)); }
};

}  // namespace mm::gui
