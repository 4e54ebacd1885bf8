// The tdes-eval stats command: the CSV in, the report (eval/stats.h) out as files and Markdown.
#pragma once

#include <string>

#include "tdes/eval/stats.h"

namespace tdes {

// tdes-eval stats: reads the CSV, computes, prints the Markdown tables, writes the files.
struct StatsCommand {
  std::string results;
  std::string json;
  std::string markdown;
  StatsOptions options;
};
int RunStatsCommand(const StatsCommand& command);

}  // namespace tdes
