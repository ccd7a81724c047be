// `metamorph-cli global`: the built binary on the inputs in tests/global/data/, valid and invalid.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>


namespace {

using nlohmann::json;
using ::testing::HasSubstr;

struct CliRun {
  int exit_code = -1;
  std::string out, err;
};

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

CliRun run_cli(const std::string& arguments) {
  const std::string dir = ::testing::TempDir();
  // One pair of files per process: ctest may run the tests in parallel.
  const std::string stem = dir + "/mm_global_" + std::to_string(getpid());
  const std::string out = stem + ".out", err = stem + ".err";
  const std::string command =
      std::string("'") + MM_BINARY_DIR "/app/metamorph-cli' " + arguments + " > '" + out + "' 2> '" + err + "'";
  const int status = std::system(command.c_str());
  CliRun r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = slurp(out);
  r.err = slurp(err);
  return r;
}

CliRun run_global(const std::string& data_file) {
  return run_cli(std::string("global '") + MM_SOURCE_DIR "/tests/global/data/" + data_file + "'");
}

TEST(GlobalCli, ThesisExample) {
  const CliRun r = run_global("thesis_example.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  const json out = json::parse(r.out);
  EXPECT_EQ(out["constraints"], json::parse(R"([{"source": ["b", "d"], "target": ["p", "s"]},
                                                {"source": ["a", "b"], "target": ["s", "t", "u"]}])"));
  EXPECT_EQ(out["removed_constraints"], json::array());
  EXPECT_EQ(out["leaves"], json::parse(R"([
    {"source": ["b"], "target": ["s"], "source_connections": ["1", "2", "3"], "target_connections": ["8", "9"]},
    {"source": ["d"], "target": ["p"], "source_connections": ["4", "5"], "target_connections": ["6", "7"]},
    {"source": ["a"], "target": ["t", "u"], "source_connections": [], "target_connections": ["10"]},
    {"source": ["c", "e", "f"], "target": ["q", "r"], "source_connections": [], "target_connections": []}])"));
  EXPECT_EQ(out["candidates"], json::parse(R"([{"mesh": "source", "components": ["e"], "candidates": ["q", "r"]},
                                               {"mesh": "source", "components": ["c"], "candidates": []}])"));
  EXPECT_EQ(out["correspondence"], json::parse(R"({
    "components": [{"source": ["a"], "target": ["t"]}, {"source": ["b"], "target": ["s"]},
                   {"source": ["c"], "target": []}, {"source": ["d"], "target": ["p"]},
                   {"source": ["e"], "target": ["q"]}, {"source": ["f"], "target": ["r"]},
                   {"source": [], "target": ["u"]}],
    "connections": [{"source": "1", "target": "8"}, {"source": "2", "target": null},
                    {"source": "3", "target": "9"}, {"source": "4", "target": "6"},
                    {"source": "5", "target": "7"}, {"source": null, "target": "10"}]})"));
  // Keys in the order of the contract.
  EXPECT_LT(r.out.find("\"constraints\""), r.out.find("\"removed_constraints\""));
  EXPECT_LT(r.out.find("\"removed_constraints\""), r.out.find("\"leaves\""));
  EXPECT_LT(r.out.find("\"leaves\""), r.out.find("\"candidates\""));
  EXPECT_LT(r.out.find("\"candidates\""), r.out.find("\"correspondence\""));
}

TEST(GlobalCli, IssueExampleUndoMergeSplitCandidates) {
  const CliRun r = run_global("issue_example.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json out = json::parse(r.out);
  EXPECT_EQ(out["constraints"], json::array());
  // The undone constraint separated a from b: the merge retires it for good, and says why.
  ASSERT_EQ(out["removed_constraints"].size(), 1u);
  EXPECT_EQ(out["removed_constraints"][0]["source"], json::parse(R"(["a"])"));
  EXPECT_EQ(out["removed_constraints"][0]["target"], json::parse(R"(["p", "q"])"));
  const std::string reason = out["removed_constraints"][0]["reason"];
  EXPECT_THAT(reason, HasSubstr("'a'"));
  EXPECT_THAT(reason, HasSubstr("'b'"));
  EXPECT_EQ(out["leaves"], json::parse(R"([{"source": ["c", "ab"], "target": ["q", "p1", "p2"],
                                            "source_connections": ["2"], "target_connections": ["6", "11"]}])"));
  EXPECT_EQ(out["candidates"], json::parse(R"([{"mesh": "source", "components": ["ab"],
                                                 "candidates": ["q", "p1", "p2"]}])"));
  // Every component and connection exactly once.
  std::multiset<std::string> seen;
  for (const json& n : out["correspondence"]["components"])
    for (const char* side : {"source", "target"})
      for (const json& c : n[side]) seen.insert(std::string(side) + ":" + c.get<std::string>());
  EXPECT_EQ(seen, (std::multiset<std::string>{"source:ab", "source:c", "target:p1", "target:p2", "target:q"}));
  EXPECT_EQ(out["correspondence"]["connections"].size(), 2u);
}

TEST(GlobalCli, MergeRemovesTheSeparatingConstraintAndRedoRestoresUndone) {
  const CliRun r = run_global("merge_removes.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json out = json::parse(r.out);
  EXPECT_EQ(out["constraints"], json::parse(R"([{"source": ["tail"], "target": ["tail"]},
                                                {"source": ["body"], "target": ["body"]}])"));
  ASSERT_EQ(out["removed_constraints"].size(), 1u);
  EXPECT_EQ(out["removed_constraints"][0]["target"], json::parse(R"(["head"])"));
  const std::string reason = out["removed_constraints"][0]["reason"];
  EXPECT_THAT(reason, HasSubstr("'body'"));
  EXPECT_THAT(reason, HasSubstr("'head'"));
  EXPECT_EQ(out["correspondence"]["components"], json::parse(R"([{"source": ["body"], "target": ["body"]},
                                                                 {"source": ["tail"], "target": ["tail"]}])"));
  EXPECT_EQ(out["correspondence"]["connections"], json::parse(R"([{"source": "s1", "target": "t1"}])"));
}

struct InvalidCase {
  const char* file;
  const char* message;
};

class GlobalCliInvalid : public ::testing::TestWithParam<InvalidCase> {};

TEST_P(GlobalCliInvalid, ExitsOneWithAMessageAndNoOutput) {
  const CliRun r = run_global(GetParam().file);
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(r.out, "");
  EXPECT_THAT(r.err, HasSubstr("error"));
  EXPECT_THAT(r.err, HasSubstr(GetParam().message));
}

INSTANTIATE_TEST_SUITE_P(
    Inputs, GlobalCliInvalid,
    ::testing::Values(InvalidCase{"invalid_unknown_component.json", "no component 'z'"},
                      InvalidCase{"invalid_empty_group.json", "source group is empty"},
                      InvalidCase{"invalid_duplicate_name.json", "component name 'a' is used twice"},
                      InvalidCase{"invalid_duplicate_connection.json", "connection id '1' is used twice"},
                      InvalidCase{"invalid_merge_not_adjacent.json", "'a' and 'c': they are not adjacent"},
                      InvalidCase{"invalid_undo_out_of_range.json", "from 1 to 1"},
                      InvalidCase{"invalid_split_unassigned.json", "connection '2' is given to neither part"},
                      InvalidCase{"invalid_unknown_op.json", "unknown operation"},
                      InvalidCase{"invalid_json.json", "not valid JSON"},
                      InvalidCase{"does_not_exist.json", "cannot read"}));

TEST(GlobalCli, MissingArgumentIsAUsageError) {
  const CliRun r = run_cli("global");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_EQ(r.out.find("\"correspondence\""), std::string::npos);
}

}  // namespace
