#include <gtest/gtest.h>

#include <sstream>

#include "apps/command.h"
#include "apps/pipeline.h"
#include "tests/apps/cli_runner.h"

namespace pif {
namespace {

TEST(Cli, HelpListsEveryCommand) {
  const Result r = RunCli({"--help"});
  EXPECT_EQ(r.code, 0);
  for (const CommandInfo& info : CommandTable()) {
    EXPECT_NE(r.out.find(info.name), std::string::npos) << info.name;
  }
}

TEST(Cli, CommandHelpShowsItsOptions) {
  const Result r = RunCli({"run", "--help"});
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("--frames"), std::string::npos) << r.out;
}

TEST(Cli, NoCommandIsUsageError) {
  const Result r = RunCli({});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
}

TEST(Cli, UnknownCommandIsUsageError) {
  const Result r = RunCli({"frobnicate"});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("frobnicate"), std::string::npos) << r.err;
}

TEST(Cli, UnknownOptionIsUsageError) {
  const Result r = RunCli({"version", "--no-such-option"});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
}

TEST(Cli, OptionsCheckNamesTheViolatedRule) {
  const Result r = RunCli({"run", "--frames", "0"});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("--frames must be"), std::string::npos) << r.err;
}

TEST(Cli, VersionJsonHasHashAndDependencies) {
  const Result r = RunCli({"version", "--json"});
  EXPECT_EQ(r.code, 0);
  for (const char* key : {"\"git_hash\"", "\"opencv\"", "\"ceres\"", "\"openexr\"", "\"eigen\""}) {
    EXPECT_NE(r.out.find(key), std::string::npos) << key;
  }
}

TEST(Cli, RunStagesAreRealCommandsOfThisBuild) {
  PipelineOptions options;
  options.out_dir = "/tmp/session";
  const std::vector<PipelineStage> stages = PipelineStages(options);
  ASSERT_EQ(stages.size(), 11u);
  EXPECT_EQ(stages.front().name, "render");
  EXPECT_EQ(stages[stages.size() - 2].name, "evaluate");
  EXPECT_EQ(stages.back().name, "report");
  for (const PipelineStage& stage : stages) {
    // A stage is a typed step of the chain or a command of this build.
    if (stage.run) {
      EXPECT_TRUE(stage.args.empty()) << stage.name;
      EXPECT_TRUE(stage.available) << stage.name;
      continue;
    }
    bool in_table = false;
    for (const CommandInfo& info : CommandTable()) in_table |= info.name == stage.args[0];
    EXPECT_EQ(stage.available, in_table) << stage.name;
    // Every path a stage writes is inside the session folder.
    for (size_t i = 1; i < stage.args.size(); ++i) {
      if (stage.args[i - 1] == "--out") {
        EXPECT_EQ(stage.args[i].rfind("/tmp/session/", 0), 0u) << stage.args[i];
      }
    }
  }
}

TEST(Cli, RunIntoAFileIsAnError) {
  const Result r = RunCli({"run", "--out", "/proc/version", "--frames", "8"});
  EXPECT_NE(r.code, 0);
  EXPECT_EQ(Lines(r.err), 1) << r.err;
}

}  // namespace
}  // namespace pif
