#include "tdes/eval/results_csv.h"

#include <gtest/gtest.h>

#include <string>

#include "tdes/core/error.h"

namespace tdes {
namespace {

// the UsageError message of parsing text, or "" when it parses
std::string ErrorOf(const std::string& text) {
  try {
    ParseResultsCsv(text, "r.csv");
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

TEST(ResultsCsv, ColumnsInAnyOrderExtraColumnsQuotesAndBlankLines) {
  const ResultsTable t = ParseResultsCsv(
      "checkpoint,success_rate,seed,method,task\r\n"
      "\"runs/a,b/x.ckpt\",0.5,0,ppo,reach\r\n"
      "\n"
      "\"say \"\"hi\"\"\",0.25,1,ppo,reach\r\n"
      "x,1,0,tdes,reach\n"
      "y,0,1,tdes,reach\n"
      "z,0.75,0,ppo,lift_cube\n"
      "z,1e-1,0,tdes,lift_cube\n",
      "r.csv");
  ASSERT_EQ(t.tasks, (std::vector<std::string>{"reach", "lift_cube"}));
  ASSERT_EQ(t.methods, (std::vector<std::string>{"ppo", "tdes"}));
  EXPECT_EQ(t.rows, 6);
  EXPECT_EQ(t.scores[0][0], (std::vector<double>{0.5, 0.25}));
  EXPECT_EQ(t.scores[0][1], (std::vector<double>{1.0, 0.0}));
  EXPECT_EQ(t.scores[1][0], (std::vector<double>{0.75}));
  EXPECT_EQ(t.scores[1][1], (std::vector<double>{0.1}));
  EXPECT_EQ(t.seeds[0][1], (std::vector<std::int64_t>{0, 1}));
}

TEST(ResultsCsv, EveryBadInputNamesFileLineAndProblem) {
  const std::string h = "task,method,seed,success_rate\n";
  EXPECT_EQ(ErrorOf(""), "r.csv: empty file (expected a header task,method,seed,success_rate)");
  EXPECT_EQ(ErrorOf("task,method,success_rate\nreach,ppo,0.5\n"),
            "r.csv:1: missing column 'seed' (the header needs task,method,seed,success_rate)");
  EXPECT_EQ(ErrorOf("task,method,seed,seed,success_rate\n"), "r.csv:1: column 'seed' twice");
  EXPECT_EQ(ErrorOf(h), "r.csv:1: no result rows after the header");
  EXPECT_EQ(ErrorOf(h + "reach,ppo,0,0.5\nreach,ppo,1\n"),
            "r.csv:3: 3 fields, expected 4 as in the header");
  EXPECT_EQ(ErrorOf(h + "reach,ppo,0,abc\n"), "r.csv:2: success_rate 'abc' is not a number");
  EXPECT_EQ(ErrorOf(h + "reach,ppo,0,0.5x\n"), "r.csv:2: success_rate '0.5x' is not a number");
  EXPECT_EQ(ErrorOf(h + "reach,ppo,0,nan\n"), "r.csv:2: success_rate 'nan' is not a number");
  EXPECT_EQ(ErrorOf(h + "reach,ppo,0,\n"), "r.csv:2: success_rate '' is not a number");
  EXPECT_EQ(ErrorOf(h + "reach,ppo,0,1.5\n"), "r.csv:2: success_rate 1.5 is outside [0, 1]");
  EXPECT_EQ(ErrorOf(h + "reach,ppo,0,-0.1\n"), "r.csv:2: success_rate -0.1 is outside [0, 1]");
  EXPECT_EQ(ErrorOf(h + "reach,ppo,1.5,0.5\n"), "r.csv:2: seed '1.5' is not an integer");
  EXPECT_EQ(ErrorOf(h + ",ppo,0,0.5\n"), "r.csv:2: empty task name");
  EXPECT_EQ(ErrorOf(h + "reach,,0,0.5\n"), "r.csv:2: empty method name");
  EXPECT_EQ(ErrorOf(h + "reach,\"ppo,0,0.5\n"), "r.csv:2: unterminated quoted field");
  EXPECT_EQ(ErrorOf(h + "reach,ppo,0,0.5\nreach,tdes,0,0.5\n\nreach,ppo,0,0.7\n"),
            "r.csv:5: duplicate row for task 'reach', method 'ppo', seed 0 (first at line 2)");
  EXPECT_EQ(ErrorOf(h + "reach,ppo,0,0.5\nreach,tdes,0,0.5\nlift,ppo,0,0.5\n"),
            "r.csv:4: task 'lift' (first row here) has no rows for method 'tdes', which other "
            "tasks have");
}

TEST(ResultsCsv, UnreadableFileIsAUsageError) {
  EXPECT_THROW(ReadResultsCsv("/nonexistent/results.csv"), UsageError);
  EXPECT_THROW(ReadResultsCsv("/tmp"), UsageError);
  try {
    ReadResultsCsv("/nonexistent/results.csv");
  } catch (const UsageError& e) {
    EXPECT_EQ(std::string(e.what()),
              "cannot read results file '/nonexistent/results.csv': No such file or directory");
  }
}

TEST(ResultsCsv, AByteOrderMarkIsNotPartOfTheHeader) {
  const ResultsTable t =
      ParseResultsCsv("\xEF\xBB\xBFtask,method,seed,success_rate\nreach,ppo,0,0.5\n", "r.csv");
  ASSERT_EQ(t.tasks.size(), 1u);
  EXPECT_EQ(t.tasks[0], "reach");
  EXPECT_EQ(t.scores[0][0][0], 0.5);
}

TEST(ResultsCsv, ADeviceIsNotAResultsFile) {
  try {
    ReadResultsCsv("/dev/zero");
    ADD_FAILURE() << "read /dev/zero";
  } catch (const UsageError& e) {
    EXPECT_EQ(
        std::string(e.what()),
        "/dev/zero: is not a regular file (a device, pipe or socket), expected a results file");
  }
}

TEST(ResultsCsv, ReadsTheFixture) {
  const ResultsTable t = ReadResultsCsv(TDES_TEST_DATA_DIR "/stats/fixture.csv");
  EXPECT_EQ(t.rows, 45);
  EXPECT_EQ(t.tasks, (std::vector<std::string>{"lift_cube", "open_drawer", "peg_insert"}));
  EXPECT_EQ(t.methods, (std::vector<std::string>{"ppo", "gaussian_es", "tdes"}));
}

}  // namespace
}  // namespace tdes
