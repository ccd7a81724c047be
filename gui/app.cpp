#include "gui/app.h"

#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>
#include <imgui_internal.h>  // ImGui::ClosePopupsExceptModals (Esc closes menus)
#include <imgui_stdlib.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <ctime>
#include <set>

#include "core/align/align.h"
#include "core/base/error.h"
#include "core/project/auto_prepare.h"
#include "core/project/commands.h"
#include "gui/component_view.h"
#include "gui/file_dialog.h"
#include "gui/frame_view.h"
#include "gui/object_view.h"
#include "gui/renderer.h"
#include "gui/settings.h"
#include "gui/text.h"
#include "gui/worker.h"

namespace mm::gui {

namespace fs = std::filesystem;

namespace {

const char* kSystemFont = "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf";
// The characters the UI font is rasterised with (pairs of first, last; zero-terminated): Latin and
// Latin-1, Greek, general punctuation (dashes, quotes, ellipsis), arrows ("tail \u2194 tail-1" in the
// messages of the local stage) and mathematical operators. DejaVu Sans has them all; Dear ImGui's
// built-in font, the fallback, has Latin-1 only, which is why the UI's own strings are plain ASCII.
const ImWchar kGlyphRanges[] = {0x0020, 0x00FF, 0x0370, 0x03FF, 0x2000, 0x206F, 0x2190, 0x21FF, 0x2200, 0x22FF, 0};

std::string file_time(fs::file_time_type t) {
  const auto sys = std::chrono::file_clock::to_sys(t);
  const std::time_t tt = std::chrono::system_clock::to_time_t(sys);
  char buffer[64];
  std::strftime(buffer, sizeof buffer, "%Y-%m-%d %H:%M:%S", std::localtime(&tt));
  return buffer;
}

// What validation repaired while loading, for the status bar.
std::string load_report(const Document& doc) {
  std::string s;
  for (Side side : {Side::kSource, Side::kTarget}) {
    const LoadedMesh& m = doc.model(side).loaded;
    for (const auto& r : m.repairs) s += cat(s.empty() ? " Repaired: " : "; ", m.display_name, ": ", r.message);
  }
  return s;
}

}  // namespace

App::App(AppOptions options) : options_(std::move(options)) {
  if (options_.config_dir.empty()) options_.config_dir = default_config_dir();
  window_ = Window::create(options_.window);
  IMGUI_CHECKVERSION();
  imgui_ = ImGui::CreateContext();
  ImGui::SetCurrentContext(imgui_);
  ImGuiIO& io = ImGui::GetIO();
  io.IniFilename = nullptr;  // the layout is fixed; nothing to remember
  io.LogFilename = nullptr;
  io.BackendPlatformName = "metamorph";
  const std::pair<int, int> keys[] = {{ImGuiKey_Tab, key::kTab},
                                      {ImGuiKey_LeftArrow, key::kLeft},
                                      {ImGuiKey_RightArrow, key::kRight},
                                      {ImGuiKey_UpArrow, key::kUp},
                                      {ImGuiKey_DownArrow, key::kDown},
                                      {ImGuiKey_PageUp, key::kPageUp},
                                      {ImGuiKey_PageDown, key::kPageDown},
                                      {ImGuiKey_Home, key::kHome},
                                      {ImGuiKey_End, key::kEnd},
                                      {ImGuiKey_Insert, key::kInsert},
                                      {ImGuiKey_Delete, key::kDelete},
                                      {ImGuiKey_Backspace, key::kBackspace},
                                      {ImGuiKey_Space, ' '},
                                      {ImGuiKey_Enter, key::kEnter},
                                      {ImGuiKey_Escape, key::kEscape},
                                      {ImGuiKey_KeyPadEnter, key::kKeypadEnter},
                                      {ImGuiKey_A, 'A'},
                                      {ImGuiKey_C, 'C'},
                                      {ImGuiKey_V, 'V'},
                                      {ImGuiKey_X, 'X'},
                                      {ImGuiKey_Y, 'Y'},
                                      {ImGuiKey_Z, 'Z'}};
  for (auto [imgui_key, code] : keys) io.KeyMap[imgui_key] = code;
  io.ClipboardUserData = window_.get();
  io.SetClipboardTextFn = [](void* user, const char* text) { static_cast<Window*>(user)->set_clipboard(text); };
  io.GetClipboardTextFn = [](void* user) -> const char* {
    static std::string text;
    text = static_cast<Window*>(user)->clipboard();
    return text.c_str();
  };
  if (!ImGui_ImplOpenGL3_Init("#version 330 core")) throw Error("cannot initialise Dear ImGui's OpenGL 3 renderer");
  renderer_ = std::make_unique<Renderer>();
  object_view_ = std::make_unique<ObjectView>();
  component_view_ = std::make_unique<ComponentView>();
  frame_view_ = std::make_unique<FrameView>();
  file_dialog_ = std::make_unique<FileDialog>();
  recent_ = std::make_unique<RecentProjects>(options_.config_dir);
  worker_ = std::make_unique<Worker>([] { Window::post_empty_event(); });
  start_ = last_frame_ = std::chrono::steady_clock::now();
  session_ = cat(
      ::getpid(), "-",
      std::chrono::duration_cast<std::chrono::seconds>(std::chrono::system_clock::now().time_since_epoch()).count());
  update_title();
}

AutosavePolicy App::autosave_policy() const {
  AutosavePolicy policy;
  if (options_.autosave_interval_s <= 0) {
    policy.commands = 0;
    policy.interval = std::chrono::seconds(0);
  } else {
    policy.commands = options_.autosave_after_commands;
    policy.interval = std::chrono::seconds(std::max<long long>(1, std::llround(options_.autosave_interval_s)));
  }
  return policy;
}

AutosaveSchedule::Clock::time_point App::clock() const {
  return start_ + std::chrono::duration_cast<AutosaveSchedule::Clock::duration>(std::chrono::duration<double>(time_));
}

void App::make_current() {
  window_->make_current();
  ImGui::SetCurrentContext(imgui_);
}

App::~App() {
  make_current();
  worker_.reset();  // joins the thread; results not delivered are dropped
  doc_.reset();
  object_view_.reset();
  component_view_.reset();
  frame_view_.reset();
  renderer_.reset();
  ImGui_ImplOpenGL3_Shutdown();
  ImGui::DestroyContext(imgui_);
}

void App::setup_imgui_style(float scale, float pixel_scale) {
  // Fonts are rasterised at device resolution (scale x pixel_scale) and drawn at 1 / pixel_scale,
  // so that they stay sharp where the framebuffer has more pixels than the window (macOS, Wayland).
  ImGuiIO& io = ImGui::GetIO();
  io.Fonts->Clear();
  ImFont* font = nullptr;
  std::error_code ec;
  const float raster = scale * pixel_scale;
  if (options_.load_system_font && fs::exists(kSystemFont, ec))
    font = io.Fonts->AddFontFromFileTTF(kSystemFont, std::round(15 * raster), nullptr, kGlyphRanges);
  system_font_ = font != nullptr;
  if (!font) {
    ImFontConfig config;
    config.SizePixels = std::round(13 * raster);
    io.Fonts->AddFontDefault(&config);
  }
  io.FontGlobalScale = 1.0f / pixel_scale;
  ImGui_ImplOpenGL3_DestroyFontsTexture();
  ImGui_ImplOpenGL3_CreateFontsTexture();

  ImGuiStyle style;
  ImGui::StyleColorsDark(&style);
  style.WindowRounding = 0;
  style.FrameRounding = 3;
  style.GrabRounding = 3;
  style.WindowBorderSize = 1;
  style.FramePadding = ImVec2(6, 4);
  style.ItemSpacing = ImVec2(8, 6);
  style.WindowPadding = ImVec2(10, 8);
  style.Colors[ImGuiCol_WindowBg] = ImVec4(0.11f, 0.12f, 0.14f, 1.0f);
  style.Colors[ImGuiCol_PopupBg] = ImVec4(0.13f, 0.14f, 0.16f, 1.0f);  // opaque over the 3D views
  style.Colors[ImGuiCol_MenuBarBg] = ImVec4(0.16f, 0.17f, 0.20f, 1.0f);
  style.Colors[ImGuiCol_TitleBg] = style.Colors[ImGuiCol_TitleBgActive] = ImVec4(0.16f, 0.19f, 0.25f, 1.0f);
  style.ScaleAllSizes(scale);
  ImGui::GetStyle() = style;
  font_scale_ = scale;
  font_pixel_scale_ = pixel_scale;
}

bool App::font_has(unsigned codepoint) const {
  const ImGuiIO& io = ImGui::GetIO();
  return !io.Fonts->Fonts.empty() && io.Fonts->Fonts[0]->FindGlyphNoFallback(static_cast<ImWchar>(codepoint));
}

void App::message(const std::string& text) {
  status_ = text;
  status_error_ = false;
}

void App::error(const std::string& text) {
  status_ = text;
  status_error_ = true;
}

bool App::unsaved() const {
  return doc_ && (doc_->modified() || recovered_);
}

void App::update_title() {
  std::string title = "Metamorph";
  if (doc_) {
    std::string name = !doc_->file().empty()     ? doc_->file().filename().string()
                       : !recovered_for_.empty() ? recovered_for_.filename().string() + " (recovered)"
                                                 : std::string("untitled");
    title = cat(name, unsaved() ? " *" : "", " - Metamorph");
  }
  if (title != title_) window_->set_title(title);  // not every frame: it is a round trip to the server
  title_ = title;
}

const std::vector<fs::path>& App::recent_projects() const {
  return recent_->paths();
}

std::optional<Rect> App::widget_rect(const std::string& name) const {
  auto it = probes_.find(name);
  if (it == probes_.end()) return std::nullopt;
  return it->second;
}

// ---- Documents ----

void App::after_saving_or_discarding(std::function<void()> then) {
  if (!unsaved()) {
    then();
    return;
  }
  after_save_ = std::move(then);
  ask_save_ = true;
}

void App::open(const fs::path& project) {
  after_saving_or_discarding([this, project] {
    const fs::path absolute = fs::absolute(project).lexically_normal();
    if (auto recovery = find_recovery(absolute)) {
      ask_recover_ = *recovery;
      return;
    }
    start_open(absolute);
  });
}

void App::offer_unsaved_recovery() {
  auto recoveries = find_unsaved_recoveries();
  if (!recoveries.empty()) ask_recover_ = recoveries.front();
}

void App::start_open(const fs::path& project) {
  const fs::path absolute = fs::absolute(project).lexically_normal();
  message(cat("Opening ", absolute.filename().string(), "..."));
  worker_->submit(
      "document", cat("Opening ", absolute.filename().string()),
      [this, absolute](Worker::Progress&) -> Worker::Finish {
        auto doc = std::make_shared<Document>(Document::open(absolute));
        return [this, doc, absolute] {
          const std::string text = cat("Opened ", absolute.filename().string(), ".", load_report(*doc));
          install(std::make_unique<Document>(std::move(*doc)), text);
          recent_->add(absolute);
        };
      },
      [this, absolute](const std::string& what) {
        error(cat("Cannot open ", absolute.filename().string(), ": ", what));
      });
}

void App::start_recover(const Recovery& recovery) {
  const std::string name =
      recovery.project.empty() ? std::string("the unsaved project") : recovery.project.filename().string();
  message(cat("Recovering ", name, "..."));
  worker_->submit(
      "document", cat("Recovering ", name),
      [this, recovery, name](Worker::Progress&) -> Worker::Finish {
        auto doc = std::make_shared<Document>(recover(recovery));
        return [this, doc, recovery, name] {
          install(std::make_unique<Document>(std::move(*doc)),
                  cat("Recovered the unsaved work of ", name, " from its autosave; save to keep it"));
          recovered_ = true;
          recovered_for_ = recovery.project;
          recovered_autosave_ = recovery.autosave;
          if (!recovery.project.empty()) recent_->add(recovery.project);
          update_title();
        };
      },
      [this, name](const std::string& what) { error(cat("Cannot recover ", name, ": ", what)); });
}

namespace {

// "Auto-prepared: 7 parts on the source and 6 on the target, 6 pairs, 5 tip feature pairs", for the
// status line once the command ran (the document then holds what was kept).
std::string auto_prepared_text(const Document& doc, const AutoPrepared& p) {
  return cat("Auto-prepared: ", p.parts[0].parts.size(), " part(s) on the source and ", p.parts[1].parts.size(),
             " on the target, ", doc.project().constraints.size(), " pair(s), ", doc.project().features.size(),
             " tip feature pair(s)");
}

}  // namespace

void App::new_from_meshes(const fs::path& source, const fs::path& target, bool align, bool prepare) {
  after_saving_or_discarding([this, source, target, align, prepare] {
    message("Loading the meshes...");
    const char* label = prepare ? "Loading the meshes, finding their parts" : align ? "Loading and aligning the meshes"
                                                                                    : "Loading meshes";
    worker_->submit(
        "document", label,
        [this, source, target, align, prepare](Worker::Progress&) -> Worker::Finish {
          auto doc = std::make_shared<Document>(Document::from_meshes(source, target));
          std::optional<Alignment> alignment;
          if (align)
            alignment = align_meshes(*doc->model(Side::kSource).loaded.mesh, *doc->model(Side::kTarget).loaded.mesh);
          std::shared_ptr<AutoPrepared> prepared;
          std::string skipped;  // why Auto-prepare did not run: the project still opens
          if (prepare) {
            // Prepared for the target as aligned: the alignment is applied here and taken back, so
            // that both become steps of the history at the apply point, in this order.
            const bool moved = alignment && !alignment->placement.is_identity();
            if (moved) doc->execute(std::make_unique<SetPlacementCommand>(Side::kTarget, alignment->placement, "Align"));
            try {
              prepared = std::make_shared<AutoPrepared>(mm::auto_prepare(*doc));
            } catch (const Error& e) {
              skipped = e.what();
            }
            if (moved) doc->undo();
          }
          return [this, doc, alignment, prepared, skipped] {
            // The status line: what was made first (the line is cut at the window's width), then the
            // placement, then the loader's repairs.
            const std::string head = cat("New project from ", doc->model(Side::kSource).loaded.display_name, " and ",
                                         doc->model(Side::kTarget).loaded.display_name, ".");
            const std::string report = load_report(*doc);
            install(std::make_unique<Document>(std::move(*doc)), head + report);
            std::string placed;
            if (alignment && alignment->placement.is_identity()) {
              placed = " The two meshes lie on each other as their files have them: the target was not moved.";
              message(head + placed + report);
            } else if (alignment) {
              // The first step of the history, so that Undo puts the target where its file has it.
              placed = cat(" The target was aligned onto the source (turned by ", format_fixed(alignment->rotation_degrees, 1),
                           " degrees, scaled by ", format_fixed(alignment->placement.scale, 3), "); Undo puts it back.");
              actions_.push_back(
                  Action::execute(std::make_unique<SetPlacementCommand>(Side::kTarget, alignment->placement, "Align"),
                                  [this, head, placed, report](const Command&) { message(head + placed + report); }));
            }
            if (!skipped.empty())
              error(cat(head, " No parts were found (", skipped, "); cut and pair the meshes by hand.", placed, report));
            if (prepared) {
              auto command = std::make_unique<AutoPrepareCommand>(*prepared);
              actions_.push_back(Action::execute(std::move(command), [this, head, placed, report](const Command& c) {
                const auto& p = static_cast<const AutoPrepareCommand&>(c).prepared();
                message(cat(head, " ", auto_prepared_text(*doc_, p), "; Undo takes them back.",
                            c.notes().empty() ? std::string() : cat(" ", c.notes().size(), " note(s) in the history."), placed,
                            report));
              }));
            }
          };
        },
        [this](const std::string& what) { error(cat("Cannot start a project: ", what)); });
  });
}

void App::auto_prepare() {
  if (!doc_) return;
  const Project project = doc_->project();
  const fs::path base = doc_->base_dir();
  const std::string name = doc_->name();
  const Document* doc = doc_.get();
  const std::uint64_t revision = doc_->revision();
  message("Auto-preparing: finding both meshes' parts...");
  worker_->submit(
      "auto-prepare", "Auto-preparing: finding parts, pairs and features",
      [this, project, base, name, doc, revision](Worker::Progress&) -> Worker::Finish {
        auto prepared = std::make_shared<AutoPrepared>(mm::auto_prepare(Document::from_project(project, base, name)));
        return [this, prepared, doc, revision] {
          if (doc_.get() != doc || doc_->revision() != revision) {
            error("Auto-prepare was not applied: the project changed while it ran. Run Edit > Auto-prepare again.");
            return;
          }
          actions_.push_back(Action::execute(std::make_unique<AutoPrepareCommand>(*prepared), [this](const Command& c) {
            const auto& p = static_cast<const AutoPrepareCommand&>(c).prepared();
            message(cat(auto_prepared_text(*doc_, p), "; Undo puts back what was there.",
                        c.notes().empty() ? std::string() : cat(" ", c.notes().size(), " note(s) in the history.")));
          }));
        };
      },
      [this](const std::string& what) { error(cat("Auto-prepare failed, nothing was changed: ", what)); });
}

void App::install(std::unique_ptr<Document> doc, std::string text) {
  doc_ = std::move(doc);
  recovered_ = false;
  recovered_for_.clear();
  object_view_->document_replaced(doc_.get());
  component_view_->document_replaced(doc_.get());
  frame_view_->document_replaced(doc_.get());
  notes_.clear();
  undone_notes_.clear();
  command_log_.clear();
  shown_revision_ = doc_->revision();
  recovered_autosave_.clear();
  schedule_.emplace(autosave_policy(), doc_->revision(), clock());
  view_ = view_after_open_.value_or(ViewKind::kObject);
  view_after_open_.reset();
  message(text);
  update_title();
}

fs::path App::autosave_path() const {
  if (!doc_) return {};
  if (doc_->file().empty() && !recovered_for_.empty()) return mm::autosave_path(recovered_for_);
  return autosave_path_for(*doc_, session_);
}

void App::autosave_now() {
  if (!doc_ || !unsaved()) return;
  // What mm::write_autosave writes (an unsaved project's autosave with absolute mesh paths), with
  // the text made here and the file written on the worker.
  const fs::path path = fs::absolute(autosave_path()).lexically_normal();
  const bool unsaved_project = doc_->file().empty() && recovered_for_.empty();
  const std::string text = project_text_in(*doc_, unsaved_project ? fs::path() : path.parent_path());
  if (schedule_) schedule_->autosaved(doc_->revision(), clock());
  worker_->submit(
      "autosave", "Autosaving",
      [path, text](Worker::Progress&) -> Worker::Finish {
        std::error_code ec;
        fs::create_directories(path.parent_path(), ec);
        if (ec)
          throw Error(cat(path.parent_path().string(), ": cannot create the autosave folder (", ec.message(),
                          "); your work is not autosaved, save it yourself"));
        write_file_atomically(path, text);
        return {};
      },
      [this](const std::string& what) { error(cat("Autosave failed: ", what)); });
}

void App::remove_autosave() {
  if (doc_) mm::remove_autosave(autosave_path());
  if (!recovered_autosave_.empty()) mm::remove_autosave(recovered_autosave_);
  recovered_autosave_.clear();
}

bool App::save() {
  if (!doc_) return false;
  if (doc_->file().empty() && recovered_for_.empty()) {
    file_action_ = FileAction::kSaveAs;
    file_dialog_->open("Save project as", FileDialog::Mode::kSave, {".mmproj"}, doc_->base_dir(), "untitled.mmproj");
    return false;
  }
  const fs::path target = doc_->file().empty() ? recovered_for_ : doc_->file();
  try {
    if (doc_->file().empty())
      doc_->save_as(target);
    else
      doc_->save();
  } catch (const Error& e) {
    error(cat("Not saved: ", e.what()));
    return false;
  }
  remove_autosave();
  recovered_ = false;
  recovered_for_.clear();
  if (schedule_) schedule_->autosaved(doc_->revision(), clock());
  recent_->add(doc_->file());
  message(cat("Saved ", doc_->file().filename().string()));
  update_title();
  return true;
}

bool App::save_as(const fs::path& path) {
  if (!doc_) return false;
  const fs::path old_autosave = autosave_path();
  try {
    doc_->save_as(path);
  } catch (const Error& e) {
    error(cat("Not saved: ", e.what()));
    return false;
  }
  mm::remove_autosave(old_autosave);
  remove_autosave();
  recovered_ = false;
  recovered_for_.clear();
  if (schedule_) schedule_->autosaved(doc_->revision(), clock());
  recent_->add(doc_->file());
  message(cat("Saved ", doc_->file().filename().string()));
  update_title();
  return true;
}

void App::request_quit() {
  after_saving_or_discarding([this] { quit_ = true; });
}

// ---- Frames ----

void App::inject(const InputEvent& event) {
  pending_input_.push_back(event);
}

bool App::busy() const {
  return worker_->busy() || !pending_input_.empty() || !actions_.empty();
}

bool App::run_until_idle(int max_frames) {
  for (int i = 0; i < max_frames; ++i) {
    step();
    if (!busy()) {
      step();
      step();
      return true;
    }
  }
  return false;
}

int App::run() {
  while (!quit_) {
    const ImGuiIO& io = ImGui::GetIO();
    const bool animate = busy() || io.WantTextInput || !object_view_->side(0).candidates.empty() ||
                         !object_view_->side(1).candidates.empty() || ImGui::IsAnyMouseDown() ||
                         (view_ == ViewKind::kFrame && frame_view_->animating()) ||
                         (view_ == ViewKind::kObject && object_view_->skeletons().preview && object_view_->skeletons().play);
    window_->poll_events(pending_input_, animate ? 0.0 : 0.25);
    step();
  }
  return 0;
}

void App::feed_input() {
  window_->poll_events(pending_input_, 0);
  ImGuiIO& io = ImGui::GetIO();
  // At most one button or key transition per frame: Dear ImGui 1.86 keeps no input queue, so a
  // press and release in one frame would be lost.
  size_t i = 0;
  for (; i < pending_input_.size(); ++i) {
    const InputEvent& e = pending_input_[i];
    bool transition = false;
    switch (e.type) {
      case InputEvent::Type::kMouseMove:
        io.MousePos = ImVec2(float(e.x), float(e.y));
        break;
      case InputEvent::Type::kMouseButton:
        io.MouseDown[static_cast<int>(e.button)] = e.down;
        io.KeyShift = e.mods.shift;
        io.KeyCtrl = e.mods.ctrl;
        io.KeyAlt = e.mods.alt;
        io.KeySuper = e.mods.super;
        transition = true;
        break;
      case InputEvent::Type::kScroll:
        io.MouseWheelH += float(e.dx);
        io.MouseWheel += float(e.dy);
        break;
      case InputEvent::Type::kKey:
        if (e.key > 0 && e.key < key::kCount) io.KeysDown[e.key] = e.down;
        io.KeyShift = e.mods.shift || io.KeysDown[key::kLeftShift] || io.KeysDown[key::kRightShift];
        io.KeyCtrl = e.mods.ctrl || io.KeysDown[key::kLeftControl] || io.KeysDown[key::kRightControl];
        io.KeyAlt = e.mods.alt || io.KeysDown[key::kLeftAlt] || io.KeysDown[key::kRightAlt];
        io.KeySuper = e.mods.super || io.KeysDown[key::kLeftSuper] || io.KeysDown[key::kRightSuper];
        transition = true;
        break;
      case InputEvent::Type::kChar:
        if (e.codepoint > 0 && e.codepoint < 0x10000) io.AddInputCharacter(e.codepoint);
        break;
      case InputEvent::Type::kCloseRequest:
        request_quit();
        break;
    }
    if (transition) {
      ++i;
      break;
    }
  }
  pending_input_.erase(pending_input_.begin(), pending_input_.begin() + static_cast<long>(i));
}

void App::step() {
  const auto now = std::chrono::steady_clock::now();
  double dt = options_.fixed_clock ? 1.0 / 60 : std::chrono::duration<double>(now - last_frame_).count();
  last_frame_ = now;
  dt = std::clamp(dt, 1e-4, 0.25);
  time_ += dt;
  make_current();

  feed_input();
  const Size ws = window_->window_size(), fb = window_->framebuffer_size();
  pixel_scale_ = ws.width > 0 && fb.width > 0 ? float(fb.width) / float(ws.width) : 1.0f;
  // HiDPI: the monitor's content scale, less what the framebuffer scale already provides (on X11 and
  // Windows windows grow in logical pixels: UI scale = content scale; on macOS and Wayland the
  // framebuffer is denser instead: UI scale 1, pixel scale 2).
  const float scale =
      options_.ui_scale > 0 ? options_.ui_scale : std::max(0.5f, window_->content_scale() / pixel_scale_);
  ui_scale_ = scale;
  ImGuiIO& io = ImGui::GetIO();
  io.DisplaySize = ImVec2(float(std::max(ws.width, 1)), float(std::max(ws.height, 1)));
  io.DisplayFramebufferScale = ImVec2(pixel_scale_, ws.height > 0 ? float(fb.height) / float(ws.height) : 1.0f);
  io.DeltaTime = static_cast<float>(dt);

  ImGui_ImplOpenGL3_NewFrame();  // creates the backend's objects on the first frame
  if (scale != font_scale_ || pixel_scale_ != font_pixel_scale_) setup_imgui_style(scale, pixel_scale_);
  ImGui::NewFrame();
  probes_.clear();
  draw_ui();
  popup_open_ = ImGui::IsPopupOpen("", ImGuiPopupFlags_AnyPopupId);
  const ImGuiWindow* tooltip = ImGui::FindWindowByName("##Tooltip_00");
  tooltip_shown_ = tooltip && tooltip->Active;
  ImGui::Render();

  // The apply point: the frame's requests, then the worker's finished results.
  apply_actions();
  worker_->deliver();
  if (doc_ && doc_->revision() != shown_revision_) {
    shown_revision_ = doc_->revision();
    object_view_->document_changed(*doc_);
  }
  update_title();
  if (doc_ && schedule_ && schedule_->due(doc_->revision(), unsaved(), clock())) autosave_now();

  renderer_->begin_frame(fb, glm::vec3(0.09f, 0.10f, 0.11f));
  if (view_ == ViewKind::kObject) object_view_->render(*renderer_, pixel_scale_);
  if (view_ == ViewKind::kComponent) component_view_->render(*renderer_, pixel_scale_);
  if (view_ == ViewKind::kFrame) frame_view_->render(*renderer_, pixel_scale_);
  ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
  renderer_->present_frame();
  window_->swap_buffers();
}

void App::apply_actions() {
  std::vector<Action> actions;
  actions.swap(actions_);
  for (auto& a : actions) {
    if (!doc_) continue;
    try {
      switch (a.kind) {
        case Action::Kind::kExecute: {
          const std::string before = doc_->text();
          const std::string name = a.command->name();
          Command* command = a.command.get();
          const std::vector<std::string> notes = doc_->execute(std::move(a.command));
          command_log_.push_back({name, before, doc_->text()});
          undone_notes_.clear();
          std::string text = name;
          for (const auto& n : notes) {
            notes_.push_back({doc_->history_size(), n});
            text += ". " + n;
          }
          message(text);
          if (a.on_done) a.on_done(*command);
          break;
        }
        case Action::Kind::kUndo: {
          if (!doc_->can_undo()) {
            message("Nothing to undo");
            break;
          }
          const std::string name = doc_->undo_name();
          doc_->undo();
          while (!notes_.empty() && notes_.back().depth > doc_->history_size()) {
            undone_notes_.push_back(notes_.back());
            notes_.pop_back();
          }
          message(cat("Undone: ", name));
          break;
        }
        case Action::Kind::kRedo: {
          if (!doc_->can_redo()) {
            message("Nothing to redo");
            break;
          }
          const std::string name = doc_->redo_name();
          doc_->redo();
          while (!undone_notes_.empty() && undone_notes_.back().depth <= doc_->history_size()) {
            notes_.push_back(undone_notes_.back());
            undone_notes_.pop_back();
          }
          message(cat("Redone: ", name));
          break;
        }
      }
    } catch (const Error& e) {
      error(e.what());  // the document is as it was
    } catch (const InternalError& e) {
      error(cat("Internal error (please report it): ", e.what()));
    }
  }
}

Image App::screenshot() const {
  window_->make_current();
  return renderer_->read_frame();
}

void App::save_screenshot(const fs::path& path) const {
  write_png(path, screenshot());
}

// ---- UI ----

void App::draw_ui() {
  ImGuiIO& io = ImGui::GetIO();
  draw_menu_bar();
  const float menu_height = ImGui::GetFrameHeight();
  const float status_height = ImGui::GetFrameHeight() + 6 * ui_scale_;
  const Rect area{{0, menu_height}, {io.DisplaySize.x, io.DisplaySize.y - status_height}};
  {
    FrameContext ctx;
    ctx.doc = doc_.get();
    ctx.actions = &actions_;
    ctx.worker = worker_.get();
    ctx.renderer = renderer_.get();
    ctx.time = time_;
    ctx.ui_scale = ui_scale_;
    ctx.pixel_scale = pixel_scale_;
    ctx.notes = &notes_;
    ctx.message = [this](const std::string& t) { message(t); };
    ctx.error = [this](const std::string& t) { error(t); };
    ctx.probes = &probes_;
    if (view_ == ViewKind::kObject) {
      object_view_->draw(ctx, area);
      if (const auto open = object_view_->take_open_request(); open && doc_) {
        // A double-clicked component: the component view on the pair containing it.
        if (const Component* c = doc_->model(open->first == kSourceSide ? Side::kSource : Side::kTarget)
                                     .decomposition.find(open->second)) {
          component_view_->enter(open->first, c->name);
          view_ = ViewKind::kComponent;
        }
      }
    } else if (view_ == ViewKind::kComponent) {
      component_view_->draw(ctx, area, object_view_->colours());
      if (component_view_->take_back_request()) view_ = ViewKind::kObject;
    } else {
      frame_view_->draw(ctx, area, object_view_->colours());
    }
  }
  draw_status_bar(Rect{{0, io.DisplaySize.y - status_height}, {io.DisplaySize.x, io.DisplaySize.y}});
  draw_dialogs();

  // Global shortcuts (Ctrl+O/S/Z/Y...), not while a dialog is open.
  if (!ImGui::IsPopupOpen("", ImGuiPopupFlags_AnyPopupId) && io.KeyCtrl) {
    auto pressed = [](int k) { return ImGui::IsKeyPressed(k, false); };
    if (pressed('O')) {
      file_action_ = FileAction::kOpen;
      file_dialog_->open("Open project", FileDialog::Mode::kOpen, {".mmproj"},
                         doc_ && !doc_->file().empty() ? doc_->file().parent_path() : fs::path());
    }
    if (pressed('N')) new_dialog_ = true;
    if (pressed('S') && doc_) {
      if (io.KeyShift) {
        file_action_ = FileAction::kSaveAs;
        file_dialog_->open("Save project as", FileDialog::Mode::kSave, {".mmproj"},
                           doc_->file().empty() ? doc_->base_dir() : doc_->file());
      } else {
        save();
      }
    }
    if (!io.WantTextInput) {
      if (pressed('Z') && !io.KeyShift) actions_.push_back(Action::undo());
      if (pressed('Y') || (pressed('Z') && io.KeyShift)) actions_.push_back(Action::redo());
    }
    if (pressed('Q')) request_quit();
  }
  if (ImGui::IsKeyPressed(key::kF1, false) && !ImGui::IsPopupOpen("", ImGuiPopupFlags_AnyPopupId)) help_ = !help_;
  // Esc closes an open menu, combo or context popup (a modal dialog handles Esc itself). This runs
  // after the views, which ignore keys while a popup is open, so the Esc that closes a menu does not
  // also clear the selection or cancel a tool.
  if (ImGui::IsKeyPressed(key::kEscape, false) && ImGui::IsPopupOpen("", ImGuiPopupFlags_AnyPopupId))
    ImGui::ClosePopupsExceptModals();
}

void App::draw_menu_bar() {
  if (!ImGui::BeginMainMenuBar()) return;
  if (ImGui::BeginMenu("File")) {
    if (ImGui::MenuItem("New from two meshes...", "Ctrl+N")) new_dialog_ = true;
    if (ImGui::MenuItem("Open...", "Ctrl+O")) {
      file_action_ = FileAction::kOpen;
      file_dialog_->open("Open project", FileDialog::Mode::kOpen, {".mmproj"},
                         doc_ && !doc_->file().empty() ? doc_->file().parent_path() : fs::path());
    }
    if (ImGui::BeginMenu("Open recent", !recent_->paths().empty())) {
      for (const auto& p : std::vector<fs::path>(recent_->paths()))
        if (ImGui::MenuItem(p.filename().string().c_str(), p.parent_path().string().c_str())) open(p);
      ImGui::Separator();
      if (ImGui::MenuItem("Clear the list")) recent_->clear();
      ImGui::EndMenu();
    }
    ImGui::Separator();
    if (ImGui::MenuItem("Save", "Ctrl+S", false, doc_ != nullptr)) save();
    if (ImGui::MenuItem("Save As...", "Ctrl+Shift+S", false, doc_ != nullptr)) {
      file_action_ = FileAction::kSaveAs;
      file_dialog_->open("Save project as", FileDialog::Mode::kSave, {".mmproj"},
                         doc_->file().empty() ? doc_->base_dir() : doc_->file());
    }
    ImGui::Separator();
    // The export itself is in the frame view's panel (format, folder, progress, cancel).
    if (ImGui::MenuItem("Export morph...", nullptr, false, doc_ != nullptr)) {
      view_ = ViewKind::kFrame;
      message("Export: choose the format and folder in the frame view's Export section");
    }
    probes_["menu/export"] = Rect{{ImGui::GetItemRectMin().x, ImGui::GetItemRectMin().y},
                                  {ImGui::GetItemRectMax().x, ImGui::GetItemRectMax().y}};
    ImGui::Separator();
    if (ImGui::MenuItem("Quit", "Ctrl+Q")) request_quit();
    ImGui::EndMenu();
  }
  const bool edit_menu = ImGui::BeginMenu("Edit");
  probes_["menu/edit-menu"] = Rect{{ImGui::GetItemRectMin().x, ImGui::GetItemRectMin().y},
                                   {ImGui::GetItemRectMax().x, ImGui::GetItemRectMax().y}};
  if (edit_menu) {
    const bool can_undo = doc_ && doc_->can_undo(), can_redo = doc_ && doc_->can_redo();
    const std::string undo = can_undo ? cat("Undo: ", doc_->undo_name()) : std::string("Undo");
    const std::string redo = can_redo ? cat("Redo: ", doc_->redo_name()) : std::string("Redo");
    if (ImGui::MenuItem(undo.c_str(), "Ctrl+Z", false, can_undo)) actions_.push_back(Action::undo());
    if (ImGui::MenuItem(redo.c_str(), "Ctrl+Y", false, can_redo)) actions_.push_back(Action::redo());
    ImGui::Separator();
    if (ImGui::MenuItem("Auto-prepare parts, pairs and features", nullptr, false, doc_ != nullptr)) auto_prepare();
    probes_["menu/auto-prepare"] = Rect{{ImGui::GetItemRectMin().x, ImGui::GetItemRectMin().y},
                                        {ImGui::GetItemRectMax().x, ImGui::GetItemRectMax().y}};
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("Cut both meshes into body, legs, neck, head, tail, horns and ears by their skeletons, pair the parts by\n"
                        "kind and place, and pair the tips of paired limbs. Replaces the components, pairs and feature\n"
                        "pairs in one step; Undo puts them back.");
    ImGui::EndMenu();
  }
  if (ImGui::BeginMenu("View")) {
    if (ImGui::MenuItem("Object view", nullptr, view_ == ViewKind::kObject)) view_ = ViewKind::kObject;
    if (ImGui::MenuItem("Component view", nullptr, view_ == ViewKind::kComponent))
      view_ = ViewKind::kComponent;
    if (ImGui::MenuItem("Frame view", nullptr, view_ == ViewKind::kFrame)) view_ = ViewKind::kFrame;
    ImGui::EndMenu();
  }
  const bool help_menu = ImGui::BeginMenu("Help");
  probes_["menu/help-menu"] = Rect{{ImGui::GetItemRectMin().x, ImGui::GetItemRectMin().y},
                                   {ImGui::GetItemRectMax().x, ImGui::GetItemRectMax().y}};
  if (help_menu) {
    if (ImGui::MenuItem("User guide and shortcuts", "F1")) help_ = true;
    probes_["menu/help"] = Rect{{ImGui::GetItemRectMin().x, ImGui::GetItemRectMin().y},
                                {ImGui::GetItemRectMax().x, ImGui::GetItemRectMax().y}};
    if (ImGui::MenuItem("About Metamorph")) about_ = true;
    ImGui::EndMenu();
  }
  ImGui::EndMainMenuBar();
}

void App::draw_status_bar(const Rect& rect) {
  ImGui::SetNextWindowPos(ImVec2(rect.min.x, rect.min.y));
  ImGui::SetNextWindowSize(ImVec2(rect.size().x, rect.size().y));
  ImGui::PushStyleVar(ImGuiStyleVar_WindowPadding, ImVec2(8 * ui_scale_, 3 * ui_scale_));
  ImGui::Begin("##status", nullptr,
               ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings |
                   ImGuiWindowFlags_NoBringToFrontOnFocus | ImGuiWindowFlags_NoFocusOnAppearing);
  ImGui::PopStyleVar();
  // Right: what the worker is doing, with a progress bar or a spinner.
  const auto activities = worker_->activities();
  std::string right;
  float fraction = -1;
  // Opening a project or its meshes, running or queued, can be cancelled here (the views cancel
  // their own stages in their panels): the document stays as it was.
  const bool cancellable = std::any_of(activities.begin(), activities.end(),
                                       [](const Worker::Activity& a) { return a.channel == "document"; });
  if (!activities.empty()) {
    right = activities.front().label;
    fraction = activities.front().fraction;
    if (activities.size() > 1) right += cat(" (+", activities.size() - 1, ")");
  } else if (doc_) {
    right = cat(count(static_cast<long long>(doc_->project().constraints.size()), "constraint"), unsaved() ? "  |  unsaved changes" : "");
  }
  const float right_width = ImGui::CalcTextSize(right.c_str()).x + (activities.empty() ? 0 : 90 * ui_scale_) +
                            (cancellable ? ImGui::CalcTextSize("Cancel").x + 24 * ui_scale_ : 0);
  // Left: the last message on one line, shortened to fit; the whole of it in a tooltip.
  const float room = rect.size().x - right_width - 40 * ui_scale_;
  std::string shown = status_.empty() ? std::string("Ready") : status_;
  if (ImGui::CalcTextSize(shown.c_str()).x > room) {
    while (!shown.empty() && ImGui::CalcTextSize((shown + "...").c_str()).x > room) shown.pop_back();
    shown += "...";
  }
  if (status_error_) ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.0f, 0.45f, 0.4f, 1.0f));
  ImGui::TextUnformatted(shown.c_str());
  if (status_error_) ImGui::PopStyleColor();
  if (ImGui::IsItemHovered() && shown != status_ && !status_.empty()) {
    ImGui::BeginTooltip();
    ImGui::PushTextWrapPos(ImGui::GetFontSize() * 40);
    ImGui::TextUnformatted(status_.c_str());
    ImGui::PopTextWrapPos();
    ImGui::EndTooltip();
  }
  probes_["status"] = Rect{{ImGui::GetItemRectMin().x, ImGui::GetItemRectMin().y},
                           {ImGui::GetItemRectMax().x, ImGui::GetItemRectMax().y}};
  ImGui::SameLine(rect.size().x - right_width - 12 * ui_scale_);
  if (!activities.empty()) {
    if (fraction >= 0) {
      ImGui::ProgressBar(fraction, ImVec2(80 * ui_scale_, 0), "");
    } else {
      const char spinner[] = "|/-\\";
      ImGui::Text("%c", spinner[static_cast<int>(time_ * 8) % 4]);
    }
    ImGui::SameLine();
  }
  ImGui::TextDisabled("%s", right.c_str());
  if (cancellable) {
    ImGui::SameLine();
    if (ImGui::SmallButton("Cancel"))
      worker_->cancel("document", "Cancelling",
                      [this] { message(doc_ ? "Cancelled; the open project is as it was" : "Cancelled"); });
    probes_["status/cancel"] = Rect{{ImGui::GetItemRectMin().x, ImGui::GetItemRectMin().y},
                                    {ImGui::GetItemRectMax().x, ImGui::GetItemRectMax().y}};
  }
  ImGui::End();
}

void App::draw_dialogs() {
  const ImGuiViewport* viewport = ImGui::GetMainViewport();
  // The file dialog: what the chosen path is for.
  if (auto chosen = file_dialog_->draw(&probes_)) {
    const FileAction action = std::exchange(file_action_, FileAction::kNone);
    switch (action) {
      case FileAction::kOpen:
        open(*chosen);
        break;
      case FileAction::kSaveAs:
        if (save_as(*chosen) && after_save_) std::exchange(after_save_, nullptr)();
        break;
      case FileAction::kNewSource:
        new_source_ = chosen->string();
        new_dialog_ = true;
        break;
      case FileAction::kNewTarget:
        new_target_ = chosen->string();
        new_dialog_ = true;
        break;
      case FileAction::kNone:
        break;
    }
  } else if (!file_dialog_->is_open() &&
             (file_action_ == FileAction::kNewSource || file_action_ == FileAction::kNewTarget)) {
    file_action_ = FileAction::kNone;  // cancelled: back to the New dialog
    new_dialog_ = true;
  } else if (!file_dialog_->is_open() && file_action_ != FileAction::kNone) {
    file_action_ = FileAction::kNone;
    after_save_ = nullptr;  // a cancelled Save As cancels what waited for it
  }

  // "Save changes?"
  const char* save_id = "Unsaved changes";
  if (ask_save_) {
    ImGui::OpenPopup(save_id);
    ask_save_ = false;
  }
  ImGui::SetNextWindowPos(viewport->GetCenter(), ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
  if (ImGui::BeginPopupModal(save_id, nullptr, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoSavedSettings)) {
    const std::string name = doc_ && !doc_->file().empty() ? doc_->file().filename().string() : "the new project";
    ImGui::Text("Save the changes to %s first?", name.c_str());
    ImGui::TextDisabled("Otherwise they are lost.");
    ImGui::Spacing();
    if (ImGui::Button("Save")) {
      ImGui::CloseCurrentPopup();
      if (save()) {
        if (after_save_) std::exchange(after_save_, nullptr)();
      }  // else: Save As is open and continues after_save_, or the save failed (status bar)
    }
    probes_["dialog/save"] = Rect{{ImGui::GetItemRectMin().x, ImGui::GetItemRectMin().y},
                                  {ImGui::GetItemRectMax().x, ImGui::GetItemRectMax().y}};
    ImGui::SameLine();
    if (ImGui::Button("Don't save")) {
      ImGui::CloseCurrentPopup();
      remove_autosave();
      recovered_ = false;
      if (after_save_) std::exchange(after_save_, nullptr)();
    }
    probes_["dialog/discard"] = Rect{{ImGui::GetItemRectMin().x, ImGui::GetItemRectMin().y},
                                     {ImGui::GetItemRectMax().x, ImGui::GetItemRectMax().y}};
    ImGui::SameLine();
    if (ImGui::Button("Cancel") || ImGui::IsKeyPressed(key::kEscape, false)) {
      ImGui::CloseCurrentPopup();
      after_save_ = nullptr;
    }
    probes_["dialog/cancel"] = Rect{{ImGui::GetItemRectMin().x, ImGui::GetItemRectMin().y},
                                    {ImGui::GetItemRectMax().x, ImGui::GetItemRectMax().y}};
    ImGui::EndPopup();
  }

  // "Recover the autosave?"
  const char* recover_id = "Recover unsaved work?";
  if (ask_recover_ && !ImGui::IsPopupOpen(recover_id)) ImGui::OpenPopup(recover_id);
  ImGui::SetNextWindowPos(viewport->GetCenter(), ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
  if (ImGui::BeginPopupModal(recover_id, nullptr,
                             ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoSavedSettings)) {
    if (ask_recover_) {
      const Recovery r = *ask_recover_;
      auto probe_item = [&](const char* name) {
        probes_[name] = Rect{{ImGui::GetItemRectMin().x, ImGui::GetItemRectMin().y},
                             {ImGui::GetItemRectMax().x, ImGui::GetItemRectMax().y}};
      };
      if (r.project.empty()) {
        ImGui::Text("A project that was never saved was left by an earlier session.");
        ImGui::Text("Its autosave is from %s.", file_time(r.autosave_time).c_str());
      } else {
        ImGui::Text("%s has an autosave from %s,", r.project.filename().string().c_str(),
                    file_time(r.autosave_time).c_str());
        if (r.project_time)
          ImGui::Text("newer than the project file (%s).", file_time(*r.project_time).c_str());
        else
          ImGui::Text("and the project file is gone.");
      }
      ImGui::TextDisabled("It holds changes of a session that ended without saving them.");
      ImGui::Spacing();
      bool close = false;
      if (ImGui::Button("Recover the autosave")) {
        close = true;
        start_recover(r);
      }
      probe_item("dialog/recover");
      ImGui::SameLine();
      if (!r.project.empty()) {
        if (ImGui::Button("Open the saved project")) {
          close = true;
          mm::remove_autosave(r.autosave);  // declined: the autosave goes
          start_open(r.project);
        }
        probe_item("dialog/open-saved");
      } else {
        if (ImGui::Button("Discard it")) {
          close = true;
          mm::remove_autosave(r.autosave);
        }
        probe_item("dialog/discard-autosave");
      }
      ImGui::SameLine();
      if (ImGui::Button("Not now") || ImGui::IsKeyPressed(key::kEscape, false)) close = true;  // the file stays
      probe_item("dialog/not-now");
      if (close) {
        ask_recover_.reset();
        ImGui::CloseCurrentPopup();
      }
    } else {
      ImGui::CloseCurrentPopup();
    }
    ImGui::EndPopup();
  }

  // "New from two meshes".
  const char* new_id = "New project from two meshes";
  if (new_dialog_ && !file_dialog_->is_open()) {
    ImGui::OpenPopup(new_id);
    new_dialog_ = false;
  }
  ImGui::SetNextWindowPos(viewport->GetCenter(), ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowSize(ImVec2(ImGui::GetFontSize() * 36, 0));
  if (ImGui::BeginPopupModal(new_id, nullptr, ImGuiWindowFlags_NoSavedSettings)) {
    const std::vector<std::string> meshes = {".obj", ".off", ".ply", ".stl"};
    auto row = [&](const char* label, std::string& field, FileAction action) {
      ImGui::PushID(label);
      ImGui::TextUnformatted(label);
      ImGui::SetNextItemWidth(-ImGui::GetFontSize() * 6);
      ImGui::InputText("##path", &field);
      probes_[cat("new/", label)] = Rect{{ImGui::GetItemRectMin().x, ImGui::GetItemRectMin().y},
                                         {ImGui::GetItemRectMax().x, ImGui::GetItemRectMax().y}};
      ImGui::SameLine();
      if (ImGui::Button("Browse...")) {
        file_action_ = action;
        ImGui::CloseCurrentPopup();
        file_dialog_->open(cat("Choose the ", label, " mesh"), FileDialog::Mode::kOpen, meshes,
                           field.empty() ? fs::path() : fs::path(field));
      }
      ImGui::PopID();
    };
    ImGui::TextWrapped("The source mesh morphs into the target mesh. OBJ groups become the initial components; a mesh without "
                       "groups is cut into parts when \"Find parts, pairs and features\" is on.");
    row("source", new_source_, FileAction::kNewSource);
    row("target", new_target_, FileAction::kNewTarget);
    ImGui::Checkbox("Align the target onto the source", &new_align_);
    probes_["new/align"] = Rect{{ImGui::GetItemRectMin().x, ImGui::GetItemRectMin().y},
                                {ImGui::GetItemRectMax().x, ImGui::GetItemRectMax().y}};
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("Turn, scale and move the target onto the source (undoable; the object view's Target placement)");
    ImGui::Checkbox("Find parts, pairs and features", &new_prepare_);
    probes_["new/prepare"] = Rect{{ImGui::GetItemRectMin().x, ImGui::GetItemRectMin().y},
                                  {ImGui::GetItemRectMax().x, ImGui::GetItemRectMax().y}};
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("Auto-prepare: cut meshes without OBJ groups into body, legs, neck, head, tail, horns and ears,\n"
                        "pair the parts and their tips (undoable; Edit > Auto-prepare does it again later)");
    ImGui::Spacing();
    ImGui::BeginDisabled(new_source_.empty() || new_target_.empty());
    if (ImGui::Button("Create")) {
      ImGui::CloseCurrentPopup();
      new_from_meshes(new_source_, new_target_, new_align_, new_prepare_);
    }
    probes_["new/create"] = Rect{{ImGui::GetItemRectMin().x, ImGui::GetItemRectMin().y},
                                 {ImGui::GetItemRectMax().x, ImGui::GetItemRectMax().y}};
    ImGui::EndDisabled();
    ImGui::SameLine();
    if (ImGui::Button("Cancel") || ImGui::IsKeyPressed(key::kEscape, false)) ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
  }

  draw_help();
  if (about_) {
    ImGui::OpenPopup("About Metamorph");
    about_ = false;
  }
  ImGui::SetNextWindowPos(viewport->GetCenter(), ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
  if (ImGui::BeginPopupModal("About Metamorph", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::Text("Metamorph: component-based 3D mesh morphing");
    ImGui::TextDisabled("After Zhao, Ong and Tan, An Interactive Framework for Component-based Morphing.");
    ImGui::TextDisabled("OpenGL: %s", window_->gl_description().c_str());
    ImGui::TextDisabled("Dear ImGui %s", IMGUI_VERSION);
    if (ImGui::Button("Close") || ImGui::IsKeyPressed(key::kEscape, false)) ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
  }
}

// The Help window: the essentials of docs/user-guide.md and the keyboard shortcuts (the guide's
// table; keep both the same).
void App::draw_help() {
  if (!help_) return;
  const ImGuiViewport* viewport = ImGui::GetMainViewport();
  const float em = ImGui::GetFontSize();
  ImGui::SetNextWindowPos(viewport->GetCenter(), ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
  ImGui::SetNextWindowSize(ImVec2(em * 44, em * 34), ImGuiCond_Appearing);
  if (!ImGui::Begin("Help: Metamorph", &help_, ImGuiWindowFlags_NoSavedSettings | ImGuiWindowFlags_NoCollapse)) {
    ImGui::End();
    return;
  }
  probes_["help/window"] = Rect{{ImGui::GetWindowPos().x, ImGui::GetWindowPos().y},
                                {ImGui::GetWindowPos().x + ImGui::GetWindowSize().x,
                                 ImGui::GetWindowPos().y + ImGui::GetWindowSize().y}};
  const ImVec4 heading(0.95f, 0.85f, 0.55f, 1);
  auto section = [&](const char* title, std::initializer_list<const char*> lines) {
    ImGui::Spacing();
    ImGui::TextColored(heading, "%s", title);
    for (const char* line : lines) {
      ImGui::Bullet();
      ImGui::TextWrapped("%s", line);
    }
  };
  if (ImGui::BeginTabBar("##help-tabs")) {
    if (ImGui::BeginTabItem("Essentials")) {
      ImGui::BeginChild("##essentials");
      ImGui::TextWrapped(
          "Metamorph morphs a source mesh into a target mesh component by component. You cut both meshes into "
          "components, pair the components that matter, and the system deduces the rest of the correspondence and "
          "the morph. The full guide is docs/user-guide.md.");
      section("Views (View menu)",
              {"Object view: both meshes side by side; tools on the left, the correspondence on the right.",
               "Component view: one component pair at a time, its feature pairs and patch layout (double-click a "
               "component to open it).",
               "Frame view: the morph itself: playback, method, keyframes, time warps, quality plots, export."});
      section("Looking around",
              {"Drag with the left button (Select tool) or the right button: rotate. Middle button or "
               "Shift + right button: pan. Wheel: zoom.",
               "F or Frame all: fit the meshes in their views. Rest the mouse on a mesh for its component, face "
               "and vertex."});
      section("Placing the target",
              {"Target placement (end of the Tools panel): Align to the source turns, scales and moves the target "
               "onto the source (undoable); turn, scale and move edit it by hand; Overlay the source draws the "
               "source's edges over the target. The New dialog aligns by default."});
      section("Automatic parts",
              {"Edit > Auto-prepare (and the New dialog, by default) cuts meshes without OBJ groups into body, "
               "legs, neck, head, tail, horns and ears, pairs them by kind and place and pairs the tips of paired "
               "parts: ordinary edits, one undo step. What it left out is under Notes on your edits."});
      section("Pairing components",
              {"Click a component to select it, Shift-click to add more; its candidates on the other mesh blink.",
               "Enter (or Pair) makes the constraint 'the selected source group corresponds to the selected target "
               "group'. Each constraint has its own Undo.",
               "The 'how' column of the complete correspondence: yours (a pair you set), deduced from your pairs, "
               "null (H1, no counterpart), assumed (H3-H5) or fallback: the system's assumptions. Hover a cell "
               "for its meaning.",
               "A row reading 'refused' is a pair the morph treats as null components (a boundary without "
               "counterpart): the sentence above the table says which boundary and the fix."});
      section("Cutting into components",
              {"Cut by plane: drag a line across the view; the plane through it, perpendicular to the screen, "
               "cuts the component at the crossing under the line. Check the preview, then Enter (Esc cancels).",
               "Assign component: click vertices counter-clockwise around a region, then Enter or click the first "
               "vertex again.",
               "Pass triangles, Merge, Split, Rename, Colour: in the Tools panel with a selection."});
      section("Skeletons and the morph",
              {"Show bones (Correspondence panel) draws the bones; drag a skeletal vertex to move it.",
               "Preview morph shows the meta-skeleton at frame f in the source view, before any local work.",
               "In the frame view, choose a meta-bone and a frame, turn or move it and Set keyframe, or drag the "
               "gizmo over the bone.",
               "The frame view's Warnings box names what makes the morph doubtful (refused pairs, a guessed "
               "correspondence, frames that collapse, fold or face away, bones turning more than 120 degrees); "
               "Quality over t plots the same figures. Gradient keeps volumes best but ignores keyframes."});
      section("Files", {"Every change is one undo step (Ctrl+Z). Ctrl+S saves; unsaved work is autosaved and "
                        "offered again after a crash."});
      ImGui::EndChild();
      ImGui::EndTabItem();
    }
    if (ImGui::BeginTabItem("Shortcuts")) {
      static const char* const kShortcuts[][2] = {
          {"Ctrl+N, Ctrl+O, Ctrl+S, Ctrl+Shift+S, Ctrl+Q", "new, open, save, save as, quit"},
          {"Ctrl+Z; Ctrl+Y or Ctrl+Shift+Z", "undo; redo"},
          {"Enter", "pair the selection; apply the cut preview; apply the picked path; component view: pair the "
                    "picks, add the link"},
          {"Esc", "close a menu; cancel the tool's work in progress, else clear the selection; cancel a dialog; "
                  "component view: clear the picks"},
          {"Backspace", "remove the last picked vertex (component view: on the side picked last)"},
          {"F", "frame both meshes (frame view: the morph)"},
          {"Space; Left, Right; Home, End", "frame view: play or pause; previous, next frame; first, last frame"},
          {"Ctrl+click", "frame view: pick the vertex and the meta-bone under the mouse"},
          {"F1", "this window"},
      };
      if (ImGui::BeginTable("##shortcuts", 2, ImGuiTableFlags_RowBg | ImGuiTableFlags_BordersInnerH)) {
        ImGui::TableSetupColumn("Key", ImGuiTableColumnFlags_WidthFixed, em * 15);
        ImGui::TableSetupColumn("Does", ImGuiTableColumnFlags_WidthStretch);
        ImGui::TableHeadersRow();
        for (const auto& row : kShortcuts) {
          ImGui::TableNextRow();
          ImGui::TableNextColumn();
          ImGui::TextWrapped("%s", row[0]);
          ImGui::TableNextColumn();
          ImGui::TextWrapped("%s", row[1]);
        }
        ImGui::EndTable();
      }
      ImGui::EndTabItem();
    }
    ImGui::EndTabBar();
  }
  ImGui::End();
}

}  // namespace mm::gui
