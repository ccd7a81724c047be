// Autosave policy, locations and recovery (core/project/autosave.h).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <thread>

#include "core/base/error.h"
#include "core/project/autosave.h"
#include "core/project/commands.h"
#include "tests/support.h"

using namespace mm;
using ::testing::HasSubstr;
namespace fs = std::filesystem;
using Clock = AutosaveSchedule::Clock;

namespace {

// A copy of the T-U demo in a scratch folder.
fs::path demo_copy(const std::string& name) {
  const fs::path dir = test::scratch_dir(name);
  for (const char* f : {"T.obj", "U.obj", "T-U.mmproj"}) fs::copy_file(test::asset(f), dir / f);
  return dir / "T-U.mmproj";
}

void add_constraint(Document& doc) { doc.execute(std::make_unique<AddConstraintCommand>(Constraint{{"central"}, {"left"}})); }

// File times can be coarse: make sure `later` is written after `earlier`'s time stamp.
void touch_later(const fs::path& later, const fs::path& earlier) {
  fs::last_write_time(later, fs::last_write_time(earlier) + std::chrono::seconds(2));
}

// Sets an environment variable for the lifetime of the object.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const std::string& value) : name_(name) {
    if (const char* old = std::getenv(name)) old_ = old;
    ::setenv(name, value.c_str(), 1);
  }
  ~ScopedEnv() {
    if (old_)
      ::setenv(name_, old_->c_str(), 1);
    else
      ::unsetenv(name_);
  }

 private:
  const char* name_;
  std::optional<std::string> old_;
};

}  // namespace

TEST(AutosavePaths, BesideTheProject) {
  EXPECT_EQ(autosave_path("/art/cow.mmproj"), fs::path("/art/cow.mmproj.autosave"));
  EXPECT_EQ(autosave_path("cow.mmproj"), fs::path("cow.mmproj.autosave"));
  EXPECT_THROW(autosave_path("/art/"), Error);
}

TEST(AutosavePaths, UnsavedProjectsUseTheXdgStateFolder) {
  {
    ScopedEnv state("XDG_STATE_HOME", "/state");
    EXPECT_EQ(unsaved_autosave_dir(), fs::path("/state/metamorph/autosave"));
    EXPECT_EQ(unsaved_autosave_path("1234-5"), fs::path("/state/metamorph/autosave/unsaved-1234-5.mmproj.autosave"));
  }
  {
    ScopedEnv state("XDG_STATE_HOME", "relative/is/ignored");
    ScopedEnv home("HOME", "/home/artist");
    EXPECT_EQ(unsaved_autosave_dir(), fs::path("/home/artist/.local/state/metamorph/autosave"));
  }
  EXPECT_THROW(unsaved_autosave_path(""), Error);
  EXPECT_THROW(unsaved_autosave_path("../escape"), Error);
  EXPECT_THROW(unsaved_autosave_path("a/b"), Error);
}

TEST(AutosavePolicy, EveryNCommands) {
  const auto t0 = Clock::now();
  AutosaveSchedule s(AutosavePolicy{3, std::chrono::minutes(5)}, 10, t0);
  EXPECT_FALSE(s.due(10, true, t0)) << "no change since the last autosave";
  EXPECT_FALSE(s.due(12, true, t0 + std::chrono::seconds(1)));
  EXPECT_TRUE(s.due(13, true, t0 + std::chrono::seconds(1)));
  EXPECT_FALSE(s.due(13, false, t0 + std::chrono::seconds(1))) << "an unmodified document loses nothing";
  s.autosaved(13, t0 + std::chrono::seconds(1));
  EXPECT_FALSE(s.due(14, true, t0 + std::chrono::seconds(2)));
  EXPECT_TRUE(s.due(16, true, t0 + std::chrono::seconds(2)));
}

TEST(AutosavePolicy, EveryMMinutesWhenSomethingChanged) {
  const auto t0 = Clock::now();
  AutosaveSchedule s(AutosavePolicy{100, std::chrono::minutes(3)}, 0, t0);
  EXPECT_FALSE(s.due(1, true, t0 + std::chrono::minutes(2)));
  EXPECT_TRUE(s.due(1, true, t0 + std::chrono::minutes(3)));
  EXPECT_FALSE(s.due(0, true, t0 + std::chrono::minutes(30))) << "nothing changed since the last autosave";
  s.autosaved(1, t0 + std::chrono::minutes(3));
  EXPECT_FALSE(s.due(2, true, t0 + std::chrono::minutes(5)));
  EXPECT_TRUE(s.due(2, true, t0 + std::chrono::minutes(6)));
}

TEST(AutosavePolicy, DefaultsAreAFewMinutesAndAFewCommands) {
  const AutosavePolicy p;
  EXPECT_GE(p.interval, std::chrono::minutes(1));
  EXPECT_LE(p.interval, std::chrono::minutes(5));
  EXPECT_GE(p.commands, 5);
  EXPECT_LE(p.commands, 50);
}

TEST(AutosavePolicy, DrivenByADocument) {
  Document doc = Document::open(demo_copy("autosave-driven"));
  const auto t0 = Clock::now();
  AutosaveSchedule s(AutosavePolicy{2, std::chrono::minutes(3)}, doc.revision(), t0);
  add_constraint(doc);
  EXPECT_FALSE(s.due(doc.revision(), doc.modified(), t0));
  doc.undo();
  EXPECT_FALSE(s.due(doc.revision(), doc.modified(), t0)) << "back at the saved state: nothing to lose";
  doc.redo();
  EXPECT_TRUE(s.due(doc.revision(), doc.modified(), t0)) << "three changes since the start";
}

TEST(Recovery, AnAutosaveNewerThanItsProjectIsOffered) {
  const fs::path project = demo_copy("recovery-offered");
  Document doc = Document::open(project);
  add_constraint(doc);
  const fs::path autosave = autosave_path(doc.file());
  write_autosave(doc, autosave);
  touch_later(autosave, project);

  const auto r = find_recovery(project);
  ASSERT_TRUE(r.has_value());
  EXPECT_EQ(r->autosave, autosave);
  EXPECT_TRUE(r->project_time.has_value());
  EXPECT_GT(r->autosave_time, *r->project_time);

  Document recovered = recover(*r);
  EXPECT_EQ(recovered.text(), doc.text()) << "the recovered document is the autosaved one";
  EXPECT_EQ(recovered.project().constraints.size(), 3u);
  EXPECT_TRUE(recovered.file().empty()) << "recovery does not overwrite the project until the user saves";
  recovered.save_as(project);
  remove_autosave(autosave);
  EXPECT_FALSE(fs::exists(autosave));
  EXPECT_FALSE(find_recovery(project).has_value());
  EXPECT_EQ(Document::open(project).text(), doc.text());
}

TEST(Recovery, AnAutosaveOlderThanItsProjectIsNotOffered) {
  const fs::path project = demo_copy("recovery-stale");
  Document doc = Document::open(project);
  add_constraint(doc);
  write_autosave(doc, autosave_path(project));
  doc.save();
  touch_later(project, autosave_path(project));
  EXPECT_FALSE(find_recovery(project).has_value());
}

TEST(Recovery, AnAutosaveEqualToItsProjectIsNotOffered) {
  const fs::path project = demo_copy("recovery-equal");
  Document doc = Document::open(project);
  write_autosave(doc, autosave_path(project));
  touch_later(autosave_path(project), project);
  EXPECT_FALSE(find_recovery(project).has_value());
}

TEST(Recovery, AnUnreadableAutosaveIsNotOffered) {
  const fs::path project = demo_copy("recovery-torn");
  {
    std::ofstream out(autosave_path(project));
    out << "{\"format\": \"metamorph-project\", \"vers";  // torn: a crash of another program
  }
  touch_later(autosave_path(project), project);
  EXPECT_FALSE(find_recovery(project).has_value());
}

TEST(Recovery, AProjectThatIsGoneStillHasItsAutosave) {
  const fs::path project = demo_copy("recovery-gone");
  Document doc = Document::open(project);
  add_constraint(doc);
  write_autosave(doc, autosave_path(project));
  fs::remove(project);
  const auto r = find_recovery(project);
  ASSERT_TRUE(r.has_value());
  EXPECT_FALSE(r->project_time.has_value());
  EXPECT_EQ(recover(*r).text(), doc.text());
}

TEST(Recovery, UnsavedProjectsAutosaveWithAbsoluteMeshPaths) {
  const fs::path state = test::scratch_dir("xdg-state");
  ScopedEnv env("XDG_STATE_HOME", state.string());
  const fs::path dir = demo_copy("unsaved-meshes").parent_path();
  Document doc = Document::from_meshes(dir / "T.obj", dir / "U.obj");
  add_constraint(doc);
  const fs::path autosave = autosave_path_for(doc, "session-1");
  EXPECT_EQ(autosave, state / "metamorph" / "autosave" / "unsaved-session-1.mmproj.autosave");
  write_autosave(doc, autosave);
  ASSERT_TRUE(fs::exists(autosave));
  const auto saved = nlohmann::json::parse(test::read_text(autosave));
  EXPECT_TRUE(fs::path(saved["source"]["mesh"].get<std::string>()).is_absolute()) << saved["source"]["mesh"];
  EXPECT_TRUE(fs::path(saved["target"]["mesh"].get<std::string>()).is_absolute());
  const auto found = find_unsaved_recoveries();
  ASSERT_EQ(found.size(), 1u);
  EXPECT_EQ(found[0].autosave, autosave);
  EXPECT_TRUE(found[0].project.empty());
  Document recovered = recover(found[0]);
  EXPECT_EQ(recovered.project().constraints, doc.project().constraints);
  EXPECT_EQ(recovered.model(Side::kSource).absolute_path, doc.model(Side::kSource).absolute_path);
  EXPECT_EQ(recovered.model(Side::kTarget).absolute_path, doc.model(Side::kTarget).absolute_path);
}

TEST(Recovery, WriteAutosaveIsAtomicAndReportsFailures) {
  const fs::path project = demo_copy("autosave-fail");
  Document doc = Document::open(project);
  try {
    write_autosave(doc, "/dev/null/x/p.mmproj.autosave");
    FAIL() << "an autosave into /dev/null/x was accepted";
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), HasSubstr("autosave"));
  }
  write_autosave(doc, autosave_path(project));
  for (const auto& e : fs::directory_iterator(project.parent_path()))
    EXPECT_EQ(e.path().filename().string().find(".tmp-"), std::string::npos) << e.path();
}
