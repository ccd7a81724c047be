// metamorph: the editor (thesis 6.1). A thin main: arguments, then the App.
//   metamorph [PROJECT.mmproj | SOURCE TARGET] [--screenshot OUT.png [--frames N] [--size WxH]]
#include <CLI/CLI.hpp>

#include <cstdio>
#include <iostream>

#include "app/common/large_pages.h"
#include "core/base/error.h"
#include "gui/app.h"
#include "gui/object_view.h"

int main(int argc, char** argv) {
  mm::app::use_large_pages(argv);
  CLI::App cli{"Metamorph: component-based 3D mesh morphing (the editor)", "metamorph"};
  std::vector<std::string> files;
  std::string screenshot, size = "1600x1000", view = "object";
  int frames = 3;
  float ui_scale = 0;
  bool names = false, no_align = false;
  cli.add_option("files", files, "A project (.mmproj), or two meshes: SOURCE TARGET (.obj, .off, .ply, .stl)")
      ->expected(0, 2);
  cli.add_option("--screenshot", screenshot,
                 "Open the project, wait until everything is computed, save the window as this PNG and exit");
  cli.add_option("--frames", frames, "With --screenshot: frames to draw after the work is done")
      ->check(CLI::Range(1, 10000));
  cli.add_option("--size", size, "Window size in logical pixels, WxH")->check([](const std::string& s) {
    int w = 0, h = 0;
    return std::sscanf(s.c_str(), "%dx%d", &w, &h) == 2 && w >= 320 && h >= 240
               ? std::string()
               : std::string("expected WxH, e.g. 1600x1000");
  });
  cli.add_option("--ui-scale", ui_scale, "Scale of fonts and spacing (default: the monitor's content scale)")
      ->check(CLI::Range(0.5f, 4.0f));
  cli.add_option("--view", view, "The view to show: object, component or frame")
      ->check(CLI::IsMember({"object", "component", "frame"}));
  cli.add_flag("--names", names, "Show component names in the viewports");
  cli.add_flag("--no-align", no_align,
               "With two meshes: leave the target where its file has it (by default it is aligned onto the source, "
               "an undoable first step)");
  bool no_prepare = false;
  cli.add_flag("--no-prepare", no_prepare,
               "With two meshes: do not cut meshes without OBJ groups into parts, pair them and their tips (by default "
               "Auto-prepare does, an undoable step)");
  CLI11_PARSE(cli, argc, argv);

  try {
    mm::gui::AppOptions options;
    std::sscanf(size.c_str(), "%dx%d", &options.window.width, &options.window.height);
    options.ui_scale = ui_scale;
    const bool shot = !screenshot.empty();
    if (shot) {
      options.window.visible = false;
      options.fixed_clock = true;
      options.autosave_interval_s = 0;
      if (ui_scale == 0) options.ui_scale = 1;
    }
    mm::gui::App app(options);
    app.object_view().display().names = names;
    // Opening installs the document later, on a step, and shows this view then.
    const auto kind = view == "component" ? mm::gui::ViewKind::kComponent
                      : view == "frame"   ? mm::gui::ViewKind::kFrame
                                          : mm::gui::ViewKind::kObject;
    app.set_view(kind);
    if (!files.empty()) app.set_view_after_open(kind);
    if (files.size() == 1)
      app.open(files[0]);
    else if (files.size() == 2)
      app.new_from_meshes(files[0], files[1], !no_align, !no_prepare);
    else if (!shot)
      app.offer_unsaved_recovery();

    if (shot) {
      app.step();
      if (!app.run_until_idle()) std::cerr << "metamorph: still busy after 2000 frames; saving anyway\n";
      for (int i = 0; i < frames; ++i) app.step();
      if (!files.empty() && !app.document()) {
        std::cerr << "metamorph: " << app.status() << "\n";
        return 1;
      }
      app.save_screenshot(screenshot);
      std::cout << "Saved " << screenshot << "\n";
      return 0;
    }
    return app.run();
  } catch (const mm::Error& e) {
    std::cerr << "metamorph: " << e.what() << "\n";
    return 1;
  }
}
