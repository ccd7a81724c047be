// Crash-safe saving (issue 11, item 3): a child process saves a large project over and over,
// alternating between two versions, and is killed with SIGKILL at a varied moment. Whatever the
// moment, the project file must be byte-identical to one of the two versions (never torn, never
// empty) and open as a Document. Document::save is text() (pure: it touches no file) followed by
// write_file_atomically (temporary file, fsync, rename, fsync of the folder); the child calls the
// latter with the two texts save produces, so that nearly every kill lands inside a save.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <random>
#include <thread>

#include "core/base/error.h"
#include "core/project/document.h"
#include "core/project/project.h"
#include "tests/support.h"

using namespace mm;
namespace fs = std::filesystem;

namespace {

// A project of a few MiB: the T-U demo with a large `keyframes` section (kept verbatim), so that
// one save takes long enough to be interrupted in the middle.
nlohmann::json big_keyframes(int version) {
  nlohmann::json frames = nlohmann::json::array();
  for (int i = 0; i < 20000; ++i)
    frames.push_back({{"frame", i}, {"version", version}, {"weights", {0.125 * i, 0.5, version * 1.0}}});
  return frames;
}

std::vector<fs::path> temporaries(const fs::path& dir) {
  std::vector<fs::path> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp-") != std::string::npos) out.push_back(e.path());
  return out;
}

}  // namespace

TEST(CrashSafeSave, SigkillDuringSaveLeavesThePreviousFileIntact) {
  const fs::path dir = test::scratch_dir("crash-safe-save");
  fs::copy_file(test::asset("T.obj"), dir / "T.obj");
  fs::copy_file(test::asset("U.obj"), dir / "U.obj");
  fs::copy_file(test::asset("T-U.mmproj"), dir / "p.mmproj");
  const fs::path file = dir / "p.mmproj";

  // The two versions the child alternates between, as save writes them.
  std::string versions[2];
  {
    Document doc = Document::open(file);
    for (int v = 0; v < 2; ++v) {
      doc.mutable_project().keyframes = big_keyframes(v);
      versions[v] = doc.text();
    }
    ASSERT_GT(versions[0].size(), 1u << 20) << "the project must be large enough for a save to be interrupted";
    doc.save();  // the file starts as version 1
  }

  std::mt19937 rng(20240611);
  const int iterations = 40;
  int killed_mid_save = 0;
  for (int it = 0; it < iterations; ++it) {
    int ready[2];
    ASSERT_EQ(::pipe(ready), 0);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      // The child: save the two versions in turn until killed. No gtest calls here.
      ::close(ready[0]);
      try {
        char byte = 1;
        if (::write(ready[1], &byte, 1) != 1) ::_exit(3);
        for (int i = 0;; ++i) write_file_atomically(file, versions[i % 2]);
      } catch (...) {
        ::_exit(2);
      }
    }
    ::close(ready[1]);
    char byte = 0;
    ASSERT_EQ(::read(ready[0], &byte, 1), 1) << "the child did not start";
    ::close(ready[0]);
    // Kill at a varied moment: from immediately to a few saves in.
    std::this_thread::sleep_for(std::chrono::microseconds(std::uniform_int_distribution<int>(0, 30000)(rng)));
    ASSERT_EQ(::kill(child, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
        << "the child ended on its own (status " << status << ") instead of being killed while saving";

    // A temporary file left behind means the kill landed inside write_file_atomically.
    const auto temps = temporaries(dir);
    if (!temps.empty()) ++killed_mid_save;
    for (const auto& t : temps) fs::remove(t);

    const std::string text = test::read_text(file);
    ASSERT_TRUE(text == versions[0] || text == versions[1])
        << "iteration " << it << ": the project file is torn (" << text.size() << " bytes; versions have "
        << versions[0].size() << " and " << versions[1].size() << ")";
    if (it % 8 == 0) {  // byte-equal to a version is enough to know it opens; check that too now and then
      try {
        Document reopened = Document::open(file);
        EXPECT_EQ(reopened.text(), text);
      } catch (const Error& e) {
        FAIL() << "iteration " << it << ": the project file does not open: " << e.what();
      }
    }
  }
  // The test proves something only if kills really land in the middle of saves.
  EXPECT_GE(killed_mid_save, iterations / 4) << "only " << killed_mid_save << " of " << iterations
                                             << " kills interrupted a save";
  RecordProperty("killed_mid_save", killed_mid_save);
}

// A save that fails (the folder is gone) reports it and leaves the document's file unchanged.
TEST(CrashSafeSave, AFailedSaveIsAnErrorAndKeepsThePreviousFile) {
  const fs::path dir = test::scratch_dir("failed-save");
  fs::copy_file(test::asset("T.obj"), dir / "T.obj");
  fs::copy_file(test::asset("U.obj"), dir / "U.obj");
  fs::copy_file(test::asset("T-U.mmproj"), dir / "p.mmproj");
  Document doc = Document::open(dir / "p.mmproj");
  const std::string before = test::read_text(dir / "p.mmproj");
  EXPECT_THROW(doc.save_as("/dev/null/p.mmproj"), Error);
  EXPECT_EQ(doc.file(), fs::absolute(dir / "p.mmproj").lexically_normal());
  EXPECT_EQ(test::read_text(dir / "p.mmproj"), before);
  EXPECT_TRUE(temporaries(dir).empty());
}
