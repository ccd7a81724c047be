#include "tests/gui/gui_driver.h"

#include <cstdlib>
#include <deque>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <thread>
#include <chrono>

namespace mm::gui::test {

std::filesystem::path source_dir() {
  return MM_SOURCE_DIR;
}
std::filesystem::path asset(const std::string& name) {
  return source_dir() / "assets" / name;
}

std::filesystem::path scratch(const std::string& name) {
  auto dir = std::filesystem::path(MM_BINARY_DIR) / "test-scratch" / "gui" / name;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

std::string read_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

double distance(const Rgb& a, const Rgb& b) {
  double d = 0;
  for (int i = 0; i < 3; ++i) d += double(a[i] - b[i]) * (a[i] - b[i]);
  return std::sqrt(d);
}

double chroma_distance(const Rgb& a, const Rgb& b) {
  const double sa = a[0] + a[1] + a[2] + 1e-9, sb = b[0] + b[1] + b[2] + 1e-9;
  double d = 0;
  for (int i = 0; i < 3; ++i) d += std::pow(a[i] / sa - b[i] / sb, 2);
  return std::sqrt(d);
}

Driver::Driver(const std::string& test_name, bool autosave, float ui_scale, std::filesystem::path state_dir)
    : dir_(scratch(test_name)) {
  if (state_dir.empty()) state_dir = dir_ / "state";
  ::setenv("XDG_STATE_HOME", std::filesystem::absolute(state_dir).c_str(), 1);
  AppOptions options;
  options.window.width = 1280;
  options.window.height = 800;
  options.window.visible = false;
  options.config_dir = dir_ / "config";
  options.fixed_clock = true;
  options.ui_scale = ui_scale;
  options.autosave_interval_s = autosave ? 1 : 0;
  app_ = std::make_unique<App>(options);
  app_->step();
}

const Document& Driver::doc() const {
  EXPECT_NE(app_->document(), nullptr);
  return *app_->document();
}

void Driver::idle() {
  ASSERT_TRUE(app_->run_until_idle()) << "the editor is still busy: " << app_->status();
}

void Driver::frames(int n) {
  for (int i = 0; i < n; ++i) app_->step();
}

void Driver::open(const std::filesystem::path& project) {
  app_->open(project);
  idle();
  ASSERT_NE(app_->document(), nullptr) << app_->status();
  // The correspondence is requested on the first frame that shows the document.
  idle();
}

void Driver::move(const glm::dvec2& p) {
  app_->inject(InputEvent::mouse_move(p.x, p.y));
  frames(1);
}

WorkerHold::WorkerHold(Worker& worker) {
  worker.submit(
      "test-hold", "Holding the worker",
      [released = released_](Worker::Progress&) -> Worker::Finish {
        while (!*released) std::this_thread::sleep_for(std::chrono::milliseconds(2));
        return [] {};
      },
      [](const std::string&) {});
}

void Driver::press_widget(const std::string& name) {
  auto rect = app_->widget_rect(name);
  ASSERT_TRUE(rect) << "no widget called " << name << " in the last frame";
  const glm::vec2 c = rect->centre();
  app_->inject(InputEvent::mouse_move(c.x, c.y));
  app_->inject(InputEvent::mouse_button(MouseButton::kLeft, true, {}));
  app_->inject(InputEvent::mouse_button(MouseButton::kLeft, false, {}));
  frames(4);
}

void Driver::click(const glm::dvec2& p, Modifiers mods, MouseButton button) {
  move(p);
  app_->inject(InputEvent::mouse_button(button, true, mods));
  app_->inject(InputEvent::mouse_button(button, false, mods));
  idle();
}

void Driver::drag(const glm::dvec2& from, const glm::dvec2& to, MouseButton button, int steps) {
  move(from);
  app_->inject(InputEvent::mouse_button(button, true));
  frames(1);
  for (int i = 1; i <= steps; ++i) move(from + (to - from) * (double(i) / steps));
  app_->inject(InputEvent::mouse_button(button, false));
  idle();
}

void Driver::key(int code, Modifiers mods) {
  // The modifiers are released with the key.
  app_->inject(InputEvent::key_event(code, true, mods));
  app_->inject(InputEvent::key_event(code, false));
  idle();
}

void Driver::type(const std::string& text) {
  for (char c : text) app_->inject(InputEvent::text(static_cast<unsigned char>(c)));
  idle();
}

void Driver::scroll_into_view(const std::string& name) {
  for (int i = 0; i < 20; ++i) {
    const auto r = app_->widget_rect(name), status = app_->widget_rect("status");
    if (!r || !status || r->max.y < status->min.y - 4) return;
    move({r->centre().x, status->min.y - 40});
    app_->inject(InputEvent::scroll(0, -3));
    frames(2);
  }
}

bool Driver::has_widget(const std::string& name) const {
  return app_->widget_rect(name).has_value();
}

void Driver::click_widget(const std::string& name, Modifiers mods) {
  auto rect = app_->widget_rect(name);
  ASSERT_TRUE(rect) << "no widget called " << name << " in the last frame";
  const auto status = app_->widget_rect("status");
  ASSERT_TRUE(!status || rect->centre().y < status->min.y - 2) << name << " is scrolled out of its panel";
  click(glm::dvec2(rect->centre()), mods);
}

ComponentId Driver::id(int side, const std::string& name) const {
  const Component* c = doc().model(side == 0 ? Side::kSource : Side::kTarget).decomposition.find(name);
  EXPECT_NE(c, nullptr) << "no component " << name;
  return c ? c->id : -1;
}

glm::dvec2 Driver::where(int side, const std::string& name) {
  app_->make_current();
  auto p = view().visible_point(side, id(side, name));
  EXPECT_TRUE(p) << name << " is not visible";
  return p ? *p : glm::dvec2(0);
}

Rgb Driver::pixel(const glm::dvec2& p) const {
  const Image image = app_->screenshot();
  const double s = app_->pixel_scale();
  const auto c = image.pixel(static_cast<int>(p.x * s), static_cast<int>(p.y * s));
  return {c[0], c[1], c[2]};
}

bool Driver::frame_has_content() const {
  const Image image = app_->screenshot();
  std::set<std::uint32_t> colours;
  for (int y = 0; y < image.height; y += 4)
    for (int x = 0; x < image.width; x += 4) {
      const auto c = image.pixel(x, y);
      colours.insert((c[0] >> 3) << 10 | (c[1] >> 3) << 5 | (c[2] >> 3));
    }
  return colours.size() > 200;
}

std::vector<std::vector<std::string>> Driver::constraints() const {
  std::vector<std::vector<std::string>> out;
  for (const auto& c : doc().project().constraints) {
    std::vector<std::string> row = c.source;
    row.push_back("|");
    row.insert(row.end(), c.target.begin(), c.target.end());
    out.push_back(row);
  }
  return out;
}

void pass_triangles(Driver& d, int side, const std::string& from, const std::string& to) {
  const auto& dec = d.doc().model(side == 0 ? Side::kSource : Side::kTarget).decomposition;
  const TriMesh& mesh = dec.mesh();
  const ComponentId c = d.id(side, from);
  const auto connections = dec.connections_between(c, d.id(side, to));
  ASSERT_FALSE(connections.empty()) << from << " and " << to << " do not touch";
  std::vector<VertexHandle> loop;
  for (auto h : connections[0]->halfedges) loop.push_back(mesh.from_vertex_handle(h));
  ASSERT_GT(loop.size(), 8u);
  const VertexHandle first = loop[0], last = loop[loop.size() / 4];
  // An inner vertex of `from`, three rings from the middle of the stretch.
  auto inner = [&](VertexHandle v) {
    for (auto f : mesh.vf_range(v))
      if (dec.component_of(f) != c) return false;
    return true;
  };
  std::map<int, int> depth;
  std::deque<VertexHandle> queue{loop[loop.size() / 8]};
  depth[queue.front().idx()] = 0;
  VertexHandle middle;
  while (!queue.empty() && !middle.is_valid()) {
    const VertexHandle v = queue.front();
    queue.pop_front();
    for (auto w : mesh.vv_range(v)) {
      if (depth.count(w.idx()) || !dec.touches(c, w)) continue;
      depth[w.idx()] = depth[v.idx()] + 1;
      if (depth[w.idx()] == 3 && inner(w)) middle = w;
      queue.push_back(w);
    }
  }
  ASSERT_TRUE(middle.is_valid());
  for (const auto& order :
       {std::vector<VertexHandle>{first, middle, last}, std::vector<VertexHandle>{last, middle, first}}) {
    for (auto v : order) d.view().click_vertex(side, v);
    d.frames(2);
    ASSERT_EQ(d.view().path().picks.size(), 3u) << d.app().status();
    d.key(key::kEnter);
    if (!d.app().status_is_error()) return;
    d.view().cancel();
    d.frames(1);
  }
}

void Driver::screenshot(const std::string& file) const {
  app_->save_screenshot(dir_ / file);
}

}  // namespace mm::gui::test
