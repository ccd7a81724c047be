// The application shell: file dialog, save and quit with unsaved work, autosave and recovery,
// recent projects, switching views, HiDPI scaling.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <fstream>
#include <thread>

#include "core/project/project.h"
#include "gui/file_dialog.h"
#include "gui/worker.h"
#include "tests/gui/gui_driver.h"

namespace mm::gui::test {
namespace {

namespace fs = std::filesystem;

// A copy of the T-U demo (project and meshes) in a scratch folder, so that tests may save it.
fs::path copy_tu(const fs::path& dir) {
  for (const char* f : {"T-U.mmproj", "T.obj", "U.obj"})
    fs::copy_file(asset(f), dir / f, fs::copy_options::overwrite_existing);
  return dir / "T-U.mmproj";
}

TEST(Shell, OpenThroughTheFileDialog) {
  MM_REQUIRE_DEMO_MESHES();
  Driver d("shell-open");
  d.open(asset("T-U.mmproj"));
  d.key('O', Modifiers{.ctrl = true});
  ASSERT_TRUE(d.app().file_dialog().is_open());
  EXPECT_EQ(d.app().file_dialog().folder(), fs::canonical(source_dir() / "assets"));
  const auto& entries = d.app().file_dialog().entries();
  EXPECT_NE(std::find(entries.begin(), entries.end(), "cow-triceratops.mmproj"), entries.end());
  EXPECT_EQ(std::find(entries.begin(), entries.end(), "cow.obj"), entries.end());  // filtered to projects
  d.screenshot("file-dialog.png");
  d.key(key::kEscape);  // Esc cancels the dialog
  EXPECT_FALSE(d.app().file_dialog().is_open());
  d.key('O', Modifiers{.ctrl = true});
  ASSERT_TRUE(d.app().file_dialog().is_open());
  d.click_widget("file-dialog/name");
  d.type("cow-triceratops.mmproj");
  d.key(key::kEnter);
  d.idle();
  EXPECT_FALSE(d.app().file_dialog().is_open());
  ASSERT_NE(d.app().document(), nullptr);
  EXPECT_EQ(d.doc().file().filename(), "cow-triceratops.mmproj");
  // It is now the most recent project.
  ASSERT_FALSE(d.app().recent_projects().empty());
  EXPECT_EQ(d.app().recent_projects().front(), fs::absolute(asset("cow-triceratops.mmproj")).lexically_normal());
}

TEST(Shell, NewProjectFromTwoMeshes) {
  Driver d("shell-new");
  d.key('N', Modifiers{.ctrl = true});
  d.frames(2);
  ASSERT_TRUE(d.has_widget("new/source"));
  d.click_widget("new/source");
  d.type(asset("T.obj").string());
  d.click_widget("new/target");
  d.type(asset("U.obj").string());
  d.click_widget("new/create");
  d.idle();
  ASSERT_NE(d.app().document(), nullptr) << d.app().status();
  d.idle();
  EXPECT_TRUE(d.app().unsaved());
  EXPECT_TRUE(d.doc().file().empty());
  EXPECT_EQ(d.doc().model(Side::kSource).decomposition.components().size(), 3u);  // the OBJ groups
  EXPECT_TRUE(d.doc().project().constraints.empty());
  EXPECT_TRUE(d.frame_has_content());
  // Never saved: it autosaves under the session's name in the state folder; Save asks for a name.
  EXPECT_EQ(d.app().autosave_path().parent_path(), d.dir() / "state" / "metamorph" / "autosave");
  EXPECT_EQ(d.app().autosave_path().filename().string().rfind("unsaved-", 0), 0u);
  d.key('S', Modifiers{.ctrl = true});
  EXPECT_TRUE(d.app().file_dialog().is_open());
  d.click_widget("file-dialog/folder");
  d.key('A', Modifiers{.ctrl = true});
  d.type(d.dir().string());
  d.key(key::kEnter);
  d.click_widget("file-dialog/name");
  d.key('A', Modifiers{.ctrl = true});
  d.type("t-u-new");
  d.click_widget("file-dialog/accept");
  EXPECT_FALSE(d.app().file_dialog().is_open());
  EXPECT_FALSE(d.app().unsaved()) << d.app().status();
  EXPECT_TRUE(fs::exists(d.dir() / "t-u-new.mmproj"))
      << d.doc().file() << " " << d.app().status();  // the extension is added
  EXPECT_EQ(read_project_file(d.dir() / "t-u-new.mmproj").source.mesh,
            fs::relative(asset("T.obj"), d.dir()).generic_string());
}

TEST(Shell, QuitAsksToSaveUnsavedWork) {
  Driver d("shell-quit");
  const fs::path project = copy_tu(d.dir());
  d.open(project);
  d.app().request_quit();
  d.frames(1);
  EXPECT_TRUE(d.app().quitting());  // nothing to save: quits at once

  Driver e("shell-quit-2");
  e.open(copy_tu(e.dir()));
  e.click_widget("history/undo/0");
  ASSERT_TRUE(e.app().unsaved());
  e.app().inject(InputEvent::close_request());  // the window's close button
  e.frames(2);
  EXPECT_FALSE(e.app().quitting());
  ASSERT_TRUE(e.has_widget("dialog/cancel"));
  e.screenshot("quit-dialog.png");
  e.click_widget("dialog/cancel");
  EXPECT_FALSE(e.app().quitting());
  EXPECT_TRUE(e.app().unsaved());
  // Save from the dialog: the file gets the change, then the editor quits.
  e.app().request_quit();
  e.frames(2);
  e.click_widget("dialog/save");
  EXPECT_TRUE(e.app().quitting());
  EXPECT_FALSE(e.app().unsaved());
  EXPECT_EQ(read_project_file(e.dir() / "T-U.mmproj").constraints.size(), 1u);
  // Don't save: quits, the file keeps what it had.
  Driver f("shell-quit-3");
  const fs::path p3 = copy_tu(f.dir());
  f.open(p3);
  f.click_widget("history/undo/0");
  f.app().request_quit();
  f.frames(2);
  f.click_widget("dialog/discard");
  EXPECT_TRUE(f.app().quitting());
  EXPECT_EQ(read_project_file(p3).constraints.size(), 2u);
}

TEST(Shell, CtrlSSavesAndTheTitleKnows) {
  Driver d("shell-save");
  const fs::path project = copy_tu(d.dir());
  d.open(project);
  d.click_widget("history/undo/1");
  ASSERT_TRUE(d.app().unsaved());
  d.key('S', Modifiers{.ctrl = true});
  EXPECT_FALSE(d.app().unsaved()) << d.app().status();
  EXPECT_EQ(read_project_file(project).constraints.size(), 1u);
  // Undoing back past the save is unsaved work again; redoing returns to the saved state.
  d.key('Z', Modifiers{.ctrl = true});
  EXPECT_TRUE(d.app().unsaved());
  d.key('Y', Modifiers{.ctrl = true});
  EXPECT_FALSE(d.app().unsaved());
}

TEST(Shell, AutosaveIsOfferedForRecoveryAfterACrash) {
  fs::path project;
  fs::path autosave;
  {
    Driver d("shell-autosave", /*autosave=*/true);
    project = copy_tu(d.dir());
    d.open(project);
    d.click_widget("history/undo/0");
    ASSERT_TRUE(d.app().unsaved());
    autosave = d.app().autosave_path();
    EXPECT_EQ(autosave, fs::path(project.string() + ".autosave"));
    d.frames(80);  // more than the 1 s autosave interval of the test clock
    d.idle();
    ASSERT_TRUE(fs::exists(autosave));
    EXPECT_EQ(read_project_file(autosave).constraints.size(), 1u);
    // The Driver goes away without saving or quitting: as after a crash.
  }
  ASSERT_TRUE(fs::exists(autosave));
  EXPECT_EQ(read_project_file(project).constraints.size(), 2u);
  // Make sure the autosave is the newer file even on coarse file-time clocks.
  fs::last_write_time(project, fs::last_write_time(autosave) - std::chrono::seconds(5));

  Driver e("shell-autosave-2");
  e.app().open(project);
  e.frames(3);
  ASSERT_TRUE(e.has_widget("dialog/recover"));
  e.screenshot("recover-dialog.png");
  e.click_widget("dialog/recover");
  e.idle();
  ASSERT_NE(e.app().document(), nullptr);
  EXPECT_EQ(e.doc().project().constraints.size(), 1u);
  EXPECT_TRUE(e.app().unsaved());  // recovered work is not saved until the user saves it
  e.key('S', Modifiers{.ctrl = true});
  EXPECT_FALSE(e.app().unsaved()) << e.app().status();
  EXPECT_EQ(read_project_file(project).constraints.size(), 1u);
  EXPECT_FALSE(fs::exists(autosave));  // saved: the autosave is gone
}

TEST(Shell, ANeverSavedProjectIsRecoveredAtTheNextStart) {
  const fs::path state = scratch("shell-unsaved-state");
  fs::path autosave;
  {
    Driver d("shell-unsaved", /*autosave=*/true, 1, state);
    d.app().new_from_meshes(asset("T.obj"), asset("U.obj"));
    d.idle();
    d.idle();
    d.click(d.where(0, "left"));
    d.click(d.where(1, "left"), Modifiers{.shift = true});
    d.key(key::kEnter);
    ASSERT_EQ(d.doc().project().constraints.size(), 1u);
    d.frames(80);
    d.idle();
    autosave = d.app().autosave_path();
    ASSERT_TRUE(fs::exists(autosave));
  }
  Driver e("shell-unsaved-2", false, 1, state);
  e.app().offer_unsaved_recovery();
  e.frames(3);
  ASSERT_TRUE(e.has_widget("dialog/recover"));
  e.click_widget("dialog/recover");
  e.idle();
  ASSERT_NE(e.app().document(), nullptr) << e.app().status();
  EXPECT_EQ(e.doc().project().constraints.size(), 1u);
  EXPECT_TRUE(e.app().unsaved());
  EXPECT_TRUE(e.doc().file().empty());
  // Saving it (under a name) removes the autosave it came from.
  ASSERT_TRUE(e.app().save_as(e.dir() / "recovered.mmproj")) << e.app().status();
  EXPECT_FALSE(fs::exists(autosave));
  EXPECT_EQ(read_project_file(e.dir() / "recovered.mmproj").constraints.size(), 1u);
}

TEST(Shell, DecliningARecoveryRemovesTheAutosave) {
  Driver d("shell-decline");
  const fs::path project = copy_tu(d.dir());
  // An autosave that differs from the project and is newer.
  Project changed = read_project_file(project);
  changed.constraints.pop_back();
  changed.source.mesh = (d.dir() / "T.obj").string();
  changed.target.mesh = (d.dir() / "U.obj").string();
  write_file_atomically(fs::path(project.string() + ".autosave"), project_text(changed));
  fs::last_write_time(project, fs::last_write_time(fs::path(project.string() + ".autosave")) - std::chrono::seconds(5));
  d.app().open(project);
  d.frames(3);
  ASSERT_TRUE(d.has_widget("dialog/open-saved"));
  d.click_widget("dialog/open-saved");
  d.idle();
  ASSERT_NE(d.app().document(), nullptr);
  EXPECT_EQ(d.doc().project().constraints.size(), 2u);  // the saved project
  EXPECT_FALSE(d.app().unsaved());
  EXPECT_FALSE(fs::exists(project.string() + ".autosave"));
}

TEST(Shell, ErrorsOpeningLeaveTheCurrentProject) {
  Driver d("shell-open-error");
  d.open(asset("T-U.mmproj"));
  const std::string before = d.doc().text();
  std::ofstream(d.dir() / "broken.mmproj") << "{\"format\": \"metamorph-project\", \"version\": 1, \"source\": 3}";
  d.app().open(d.dir() / "broken.mmproj");
  d.idle();
  EXPECT_TRUE(d.app().status_is_error());
  EXPECT_NE(d.app().status().find("broken.mmproj"), std::string::npos) << d.app().status();
  EXPECT_EQ(d.doc().text(), before);
  EXPECT_EQ(d.doc().file().filename(), "T-U.mmproj");
}

// Issue 19: opening a project can be cancelled from the status bar; the project that was open stays,
// unchanged, and nothing of the other is installed. The worker is held busy by a job of the test so
// that the cancel comes while the open waits (deterministic; a running open is dropped the same way
// when it ends).
TEST(Shell, OpeningCanBeCancelledFromTheStatusBar) {
  Driver d("shell-open-cancel");
  d.open(asset("T-U.mmproj"));
  const std::string before = d.doc().text();
  std::ofstream(d.dir() / "other.mmproj") << read_text(asset("T-U.mmproj"));
  for (const char* f : {"T.obj", "U.obj"}) fs::copy_file(asset(f), d.dir() / f);
  WorkerHold hold(d.app().worker());
  d.app().open(d.dir() / "other.mmproj");
  d.frames(3);
  ASSERT_TRUE(d.has_widget("status/cancel")) << "no Cancel in the status bar while a project opens";
  d.screenshot("opening.png");
  d.press_widget("status/cancel");  // a click that does not wait for the held worker
  hold.release();
  d.idle();
  EXPECT_FALSE(d.app().status_is_error()) << d.app().status();
  EXPECT_NE(d.app().status().find("Cancelled"), std::string::npos) << d.app().status();
  EXPECT_EQ(d.doc().file().filename(), "T-U.mmproj");
  EXPECT_EQ(d.doc().text(), before);
  EXPECT_FALSE(d.has_widget("status/cancel"));
}

TEST(Shell, TheComponentViewReplacesTheObjectViewAndComesBack) {
  Driver d("shell-views");
  d.open(asset("T-U.mmproj"));
  EXPECT_TRUE(d.has_widget("viewport/source"));
  d.app().set_view(ViewKind::kComponent);
  d.idle();
  EXPECT_FALSE(d.has_widget("viewport/source"));
  EXPECT_TRUE(d.has_widget("component/back"));
  d.click_widget("component/back");
  EXPECT_EQ(d.app().view(), ViewKind::kObject);
  EXPECT_TRUE(d.has_widget("viewport/source"));
}

TEST(Shell, TheUiScalesForHiDpi) {
  float heights[2];
  for (int i = 0; i < 2; ++i) {
    Driver d(i == 0 ? "shell-scale-1" : "shell-scale-2", false, i == 0 ? 1.0f : 2.0f);
    d.open(asset("T-U.mmproj"));
    heights[i] = d.app().widget_rect("tool/select")->size().y;
    EXPECT_TRUE(d.frame_has_content());
  }
  EXPECT_NEAR(heights[1] / heights[0], 2.0, 0.25);
}

// The UI font has the characters of the core's messages ("tail \u2194 tail-1", "`a`\u2013`b`"), which
// showed as "?" with the default ranges (issue 21, item 2).
TEST(Shell, TheFontHasTheCharactersOfTheMessages) {
  Driver d("shell-font");
  d.frames(2);
  d.app().make_current();
  if (!d.app().system_font())
    GTEST_SKIP() << "DejaVu Sans (fonts-dejavu-core) is not installed; the built-in font has Latin-1 only";
  for (unsigned c : {0x2194u, 0x2192u, 0x2013u, 0x2014u, 0x2026u, 0x00D7u, 0x2264u, 0x03B1u})
    EXPECT_TRUE(d.app().font_has(c)) << "U+" << std::hex << c;
}

// Help > User guide and shortcuts (or F1) opens the Help window; Esc closes an open menu without
// clearing the selection (issue 21, item 7).
TEST(Shell, HelpWindowAndEscClosesAMenu) {
  Driver d("shell-help");
  d.open(asset("T-U.mmproj"));
  d.click(d.where(0, "left"));
  ASSERT_EQ(d.view().side(0).selection.size(), 1u);
  d.click_widget("menu/help-menu");
  d.frames(2);
  ASSERT_TRUE(d.app().popup_open()) << "the Help menu did not open";
  d.key(key::kEscape);
  d.frames(2);
  EXPECT_FALSE(d.app().popup_open()) << "Esc left the menu open";
  EXPECT_EQ(d.view().side(0).selection.size(), 1u) << "the Esc that closed the menu also cleared the selection";

  d.click_widget("menu/help-menu");
  d.frames(2);
  ASSERT_TRUE(d.has_widget("menu/help"));
  d.click_widget("menu/help");
  d.frames(2);
  EXPECT_TRUE(d.app().help_open());
  ASSERT_TRUE(d.has_widget("help/window"));
  d.screenshot("help.png");
  d.key(key::kF1);
  d.frames(2);
  EXPECT_FALSE(d.app().help_open());
  EXPECT_FALSE(d.has_widget("help/window"));
  d.key(key::kF1);
  d.frames(2);
  EXPECT_TRUE(d.has_widget("help/window"));
}

}  // namespace
}  // namespace mm::gui::test
