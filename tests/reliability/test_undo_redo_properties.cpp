// Undo/redo as a property (issue 11, item 4): seeded pseudo-random sequences of every command kind,
// valid and invalid mixed, interleaved with undo and redo, on both demo projects and on a T whose
// arms are one group of two pieces (so that splits succeed). run_script (tests/fuzz/command_script.h)
// checks after every operation that the document's text matches a model of the history, that refused
// commands change nothing, and at the end that undoing everything gives the byte-identical starting
// text and decompositions, redoing everything the final text, and the final text reopens to itself.
//
// METAMORPH_PROPERTY_SEED=<n> reruns from seed n, METAMORPH_PROPERTY_CASES=<k> runs k cases per
// document (defaults: seed 1, the case counts below).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <random>

#include "core/base/error.h"
#include "core/project/commands.h"
#include "tests/fuzz/command_script.h"
#include "tests/support.h"

using namespace mm;
using mm::fuzz::ScriptDocument;
using mm::fuzz::ScriptStats;

namespace {

unsigned env_or(const char* name, unsigned fallback) {
  const char* v = std::getenv(name);
  return v && *v ? static_cast<unsigned>(std::strtoul(v, nullptr, 10)) : fallback;
}

std::vector<std::uint8_t> random_bytes(unsigned seed, size_t n) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> byte(0, 255);
  std::vector<std::uint8_t> out(n);
  for (auto& b : out) b = static_cast<std::uint8_t>(byte(rng));
  return out;
}

// Runs `cases` seeded scripts on one document (reused: each script must leave it as it found it).
ScriptStats run_cases(ScriptDocument which, const char* label, unsigned cases, int steps) {
  const unsigned first = env_or("METAMORPH_PROPERTY_SEED", 1);
  cases = env_or("METAMORPH_PROPERTY_CASES", cases);
  Document doc = fuzz::open_script_document(which, test::source_dir() / "assets", test::scratch_dir(cat("props-", label)));
  const std::string pristine = doc.text();
  ScriptStats total;
  for (unsigned seed = first; seed < first + cases; ++seed) {
    const auto bytes = random_bytes(seed, static_cast<size_t>(steps) * 12);
    fuzz::ByteReader in(bytes.data(), bytes.size());
    fuzz::ScriptOptions options;
    options.max_steps = steps;
    try {
      total.add(fuzz::run_script(doc, in, options));
    } catch (const fuzz::Finding& f) {
      ADD_FAILURE() << label << ", seed " << seed << " (rerun: METAMORPH_PROPERTY_SEED=" << seed
                    << " METAMORPH_PROPERTY_CASES=1 --gtest_filter=*" << label << "*):\n"
                    << f.what();
      return total;
    } catch (const std::exception& e) {
      ADD_FAILURE() << label << ", seed " << seed << ": uncaught exception: " << e.what();
      return total;
    }
    EXPECT_EQ(doc.text(), pristine) << label << ", seed " << seed;
  }
  return total;
}

// Every kind was both accepted and refused somewhere: the sequences really mix valid and invalid
// commands, so the properties were exercised (a generator that only produces refusals proves
// nothing).
void expect_mixed(const ScriptStats& s, const std::vector<std::string>& kinds) {
  for (const auto& kind : kinds) {
    EXPECT_GT(s.accepted.count(kind) ? s.accepted.at(kind) : 0, 0) << kind << " was never accepted";
    EXPECT_GT(s.refused.count(kind) ? s.refused.at(kind) : 0, 0) << kind << " was never refused";
  }
}

const std::vector<std::string> kEveryKind = {"undo",   "redo",       "add_constraint", "remove_constraint", "set_colour",
                                             "add_feature_pair", "remove_feature_pair", "cut", "assign", "merge",
                                             "pass", "rename"};

}  // namespace

TEST(UndoRedoProperty, TUDemo) {
  const auto stats = run_cases(ScriptDocument::kTU, "TUDemo", 60, 48);
  expect_mixed(stats, kEveryKind);
}

TEST(UndoRedoProperty, CowTriceratopsDemo) {
  MM_REQUIRE_DEMO_MESHES();
  const auto stats = run_cases(ScriptDocument::kCowTriceratops, "CowTriceratopsDemo", 8, 40);
  expect_mixed(stats, {"undo", "add_constraint", "set_colour", "cut", "merge", "rename"});
}

TEST(UndoRedoProperty, SplittableT) {
  const auto stats = run_cases(ScriptDocument::kSplittableT, "SplittableT", 40, 32);
  EXPECT_GT(stats.accepted.count("split") ? stats.accepted.at("split") : 0, 0) << "no split was accepted";
  EXPECT_GT(stats.refused.count("split") ? stats.refused.at("split") : 0, 0) << "no split was refused";
}

// Found by the `commands` fuzz target: a feature pair whose vertex count does not fit its type was
// accepted, and the project saved with it could not be opened again.
TEST(UndoRedoProperty, FeaturePairsMustFitTheirType) {
  Document doc = fuzz::open_script_document(ScriptDocument::kTU, test::source_dir() / "assets", test::scratch_dir("props-features"));
  const std::string before = doc.text();
  const std::vector<std::pair<FeatureSpec, std::string>> wrong = {
      {{FeatureType::kVertex, {1, 2}}, "a feature vertex has exactly one vertex"},
      {{FeatureType::kVertex, {}}, "a feature vertex has exactly one vertex"},
      {{FeatureType::kLine, {1}}, "a feature line needs at least 2 vertices"},
      {{FeatureType::kLoop, {1, 2}}, "a feature loop needs at least 3 vertices"}};
  for (const auto& [feature, message] : wrong) {
    try {
      doc.execute(std::make_unique<AddFeaturePairCommand>(FeaturePairSpec{{FeatureType::kVertex, {0}}, feature}));
      ADD_FAILURE() << "accepted: " << message;
    } catch (const Error& e) {
      EXPECT_THAT(e.what(), ::testing::HasSubstr("the target feature: " + message));
    }
    EXPECT_EQ(doc.text(), before);
  }
  // Well-shaped features get past the shape rule (they may still be refused for where they lie).
  try {
    doc.execute(std::make_unique<AddFeaturePairCommand>(FeaturePairSpec{{FeatureType::kLine, {0, 1}}, {FeatureType::kLoop, {0, 1, 2}}}));
  } catch (const Error& e) {
    EXPECT_THAT(e.what(), ::testing::Not(::testing::HasSubstr("needs at least")));
  }
  EXPECT_NO_THROW(project_from_json(nlohmann::json::parse(doc.text()), "p.mmproj"));
}
