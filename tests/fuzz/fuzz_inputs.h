// What each libFuzzer target does with one input, shared with the unit test that replays the
// inputs kept in tests/data/fuzz/. Every input either works or throws UsageError (the apps'
// exit 2); a crash, a hang, a sanitizer report or any other exception is a defect.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "tdes/core/checkpoint.h"
#include "tdes/core/config.h"
#include "tdes/core/error.h"
#include "tdes/core/hash.h"
#include "tdes/eval/results_csv.h"
#include "tdes/eval/stats.h"
#include "tdes/exp/run_config.h"

namespace tdes::fuzz {

// YAML text, then optionally a NUL byte and one --set override per line
inline void ConfigInput(std::string_view input) {
  const std::size_t nul = input.find('\0');
  const std::string yaml(input.substr(0, nul));
  std::vector<std::string> sets;
  if (nul != std::string_view::npos) {
    std::stringstream lines{std::string(input.substr(nul + 1))};
    for (std::string line; std::getline(lines, line);) sets.push_back(line);
  }
  Config c;
  try {
    c = ParseConfig(yaml, "fuzz.yaml", sets, CheckRunConfig);
  } catch (const UsageError&) {
    return;
  }
  // what run folders and checkpoints store (config.yaml, the checkpoints' JSON) reads back as the
  // same config; refusing it (UsageError) is a defect too
  const nlohmann::json resolved = ConfigToJson(c);
  if (ConfigToJson(ConfigFromJson(resolved, "fuzz.json", CheckRunConfig)) != resolved) {
    throw std::logic_error("the resolved config does not round-trip through JSON");
  }
  if (ConfigToJson(ParseConfig(ConfigToYaml(c), "config.yaml", {}, CheckRunConfig)) != resolved) {
    throw std::logic_error("the resolved config does not round-trip through config.yaml");
  }
}

namespace detail {

// builds a CBOR document like json::from_cbor, giving up on nesting deeper than 64 levels (the
// library's reader refuses those; this copy only keeps the harness off a deep recursion)
class ShallowCbor : public nlohmann::detail::json_sax_dom_parser<nlohmann::json> {
 public:
  explicit ShallowCbor(nlohmann::json& j) : json_sax_dom_parser(j, false) {}
  bool start_object(std::size_t n) {
    return ++depth_ <= 64 && json_sax_dom_parser::start_object(n);
  }
  bool end_object() {
    --depth_;
    return json_sax_dom_parser::end_object();
  }
  bool start_array(std::size_t n) { return ++depth_ <= 64 && json_sax_dom_parser::start_array(n); }
  bool end_array() {
    --depth_;
    return json_sax_dom_parser::end_array();
  }

 private:
  int depth_ = 0;
};

// the checksum a checkpoint document needs (checkpoint.h: FNV-1a 64 of its CBOR with checksum 0)
inline std::uint64_t Checksum(nlohmann::json j) {
  j["checksum"] = 0;
  const std::vector<std::uint8_t> cbor = nlohmann::json::to_cbor(j);
  return Fnv1a(std::string_view(reinterpret_cast<const char*>(cbor.data()), cbor.size()));
}

}  // namespace detail

// the bytes of a checkpoint file; a CBOR map also goes through the field checks with its checksum
// made right (a mutated file almost never passes the checksum, and the checks behind it are
// where the reader meets sizes and values)
inline void CheckpointInput(std::string_view bytes) {
  {
    nlohmann::json j;
    detail::ShallowCbor sax(j);
    bool ok = false;
    try {
      ok = nlohmann::json::sax_parse(bytes, &sax, nlohmann::json::input_format_t::cbor);
    } catch (const nlohmann::json::exception&) {
    }
    if (ok && j.is_object()) {
      j["checksum"] = detail::Checksum(j);
      try {
        const Checkpoint c = CheckpointFromJson(j, "fuzz.ckpt");
        (void)CheckpointFromJson(CheckpointToJson(c), "round trip");
      } catch (const UsageError&) {
      }
    }
  }
  static const std::filesystem::path file =
      std::filesystem::temp_directory_path() /
      ("tdes_checkpoint_fuzz_" + std::to_string(::getpid()) + ".ckpt");
  std::FILE* f = std::fopen(file.c_str(), "wb");
  if (f == nullptr) return;
  std::fwrite(bytes.data(), 1, bytes.size(), f);
  std::fclose(f);
  try {
    const Checkpoint c = LoadCheckpoint(file);
    (void)CheckpointFromJson(CheckpointToJson(c), "round trip");
  } catch (const UsageError&) {
  }
  std::filesystem::remove(file);
}

// a results CSV; tables that parse also go through the statistics (few bootstrap reps)
inline void ResultsCsvInput(std::string_view text) {
  try {
    const ResultsTable table = ParseResultsCsv(text, "fuzz.csv");
    if (table.rows > 2000) return;  // the bootstrap's cost, not its correctness
    StatsOptions o;
    o.reps = 20;
    o.profile_reps = 20;
    o.profile_points = 5;
    (void)ComputeStats(table, o);
  } catch (const UsageError&) {
  }
}

}  // namespace tdes::fuzz
