#include "tdes/core/config.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>

#include "tdes/core/error.h"
#include "tdes/core/files.h"
// the registry names the valid tasks; reading it here lets an unknown task name its line
#include "tdes/env/registry.h"

namespace tdes {
namespace {

class Ctx {
 public:
  Ctx(std::string source, std::map<std::string, std::string> overrides)
      : source_(std::move(source)), overrides_(std::move(overrides)) {}

  std::string Where(const YAML::Node& node, const std::string& path) const {
    // an override of this key or of a parent section
    for (const auto& [key, text] : overrides_) {
      if (path == key || path.rfind(key + ".", 0) == 0 || path.rfind(key + "[", 0) == 0) {
        return "--set " + text;
      }
    }
    const YAML::Mark m = node.Mark();
    if (m.line < 0) return source_;
    return source_ + ":" + std::to_string(m.line + 1) + ":" + std::to_string(m.column + 1);
  }
  [[noreturn]] void Fail(const YAML::Node& node, const std::string& path,
                         const std::string& what) const {
    throw UsageError(Where(node, path) + ": " + path + ": " + what);
  }
  const std::string& source() const { return source_; }

 private:
  std::string source_;
  std::map<std::string, std::string> overrides_;
};

std::string Shown(const YAML::Node& n) {
  if (n.IsScalar()) return "'" + n.Scalar() + "'";
  if (n.IsSequence()) return "a list";
  if (n.IsMap()) return "a map";
  return "nothing";
}

double ReadDouble(const Ctx& ctx, const YAML::Node& n, const std::string& path) {
  if (!n.IsScalar()) ctx.Fail(n, path, "expected a number, got " + Shown(n));
  double x;
  try {
    x = n.as<double>();
  } catch (const YAML::Exception&) {
    ctx.Fail(n, path, "expected a number, got " + Shown(n));
  }
  if (!std::isfinite(x)) ctx.Fail(n, path, "expected a finite number, got " + Shown(n));
  return x;
}

std::int64_t ReadInt(const Ctx& ctx, const YAML::Node& n, const std::string& path) {
  if (!n.IsScalar()) ctx.Fail(n, path, "expected an integer, got " + Shown(n));
  try {
    return n.as<std::int64_t>();
  } catch (const YAML::Exception&) {
  }
  // accept integral floats such as 5e7
  double x;
  try {
    x = n.as<double>();
  } catch (const YAML::Exception&) {
    ctx.Fail(n, path, "expected an integer, got " + Shown(n));
  }
  if (!std::isfinite(x) || x != std::floor(x) || std::abs(x) > 9.0e15) {
    ctx.Fail(n, path, "expected an integer, got " + Shown(n));
  }
  return static_cast<std::int64_t>(x);
}

bool ReadBool(const Ctx& ctx, const YAML::Node& n, const std::string& path) {
  if (!n.IsScalar()) ctx.Fail(n, path, "expected true or false, got " + Shown(n));
  try {
    return n.as<bool>();
  } catch (const YAML::Exception&) {
    ctx.Fail(n, path, "expected true or false, got " + Shown(n));
  }
}

std::string ReadString(const Ctx& ctx, const YAML::Node& n, const std::string& path) {
  if (!n.IsScalar()) ctx.Fail(n, path, "expected a string, got " + Shown(n));
  return n.Scalar();
}

std::string Choices(const std::vector<std::string>& valid) {
  std::string s;
  for (const auto& v : valid) s += (s.empty() ? "" : ", ") + v;
  return s;
}

std::string ReadChoice(const Ctx& ctx, const YAML::Node& n, const std::string& path,
                       const std::vector<std::string>& valid) {
  const std::string s = ReadString(ctx, n, path);
  if (std::find(valid.begin(), valid.end(), s) == valid.end()) {
    ctx.Fail(n, path, "expected one of " + Choices(valid) + ", got '" + s + "'");
  }
  return s;
}

std::string Num(double x) {
  char buf[64];
  auto res = std::to_chars(buf, buf + sizeof(buf), x);
  return std::string(buf, res.ptr);
}

// range checks: name the bound in the message
void Require(const Ctx& ctx, const YAML::Node& n, const std::string& path, bool ok,
             const std::string& expected, const std::string& got) {
  if (!ok) ctx.Fail(n, path, "expected " + expected + ", got " + got);
}

double Positive(const Ctx& ctx, const YAML::Node& n, const std::string& path) {
  const double x = ReadDouble(ctx, n, path);
  Require(ctx, n, path, x > 0.0, "a number > 0", Num(x));
  return x;
}
double NonNegative(const Ctx& ctx, const YAML::Node& n, const std::string& path) {
  const double x = ReadDouble(ctx, n, path);
  Require(ctx, n, path, x >= 0.0, "a number >= 0", Num(x));
  return x;
}
double Unit(const Ctx& ctx, const YAML::Node& n, const std::string& path) {
  const double x = ReadDouble(ctx, n, path);
  Require(ctx, n, path, x >= 0.0 && x <= 1.0, "a number in [0, 1]", Num(x));
  return x;
}
double HalfOpenUnit(const Ctx& ctx, const YAML::Node& n, const std::string& path) {
  const double x = ReadDouble(ctx, n, path);
  Require(ctx, n, path, x > 0.0 && x <= 1.0, "a number in (0, 1]", Num(x));
  return x;
}
// one number for every action dimension or a list of one per dimension (ReadConfig checks the
// length against the task's action dimension once the task is known); [] reads as empty
std::vector<double> PerDimension(const Ctx& ctx, const YAML::Node& n, const std::string& path,
                                 double (*read)(const Ctx&, const YAML::Node&, const std::string&),
                                 const std::string& expected) {
  std::vector<double> v;
  if (n.IsScalar()) {
    v.push_back(read(ctx, n, path));
  } else if (n.IsSequence()) {
    for (std::size_t k = 0; k < n.size(); ++k)
      v.push_back(read(ctx, n[k], path + "[" + std::to_string(k) + "]"));
  } else {
    ctx.Fail(n, path, "expected " + expected + " or a list of them, got " + Shown(n));
  }
  return v;
}
int IntAtLeast(const Ctx& ctx, const YAML::Node& n, const std::string& path, std::int64_t lo,
               std::int64_t hi = std::numeric_limits<int>::max()) {
  const std::int64_t x = ReadInt(ctx, n, path);
  const std::string expected =
      hi == std::numeric_limits<int>::max()
          ? "an integer >= " + std::to_string(lo)
          : "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  Require(ctx, n, path, x >= lo && x <= hi, expected, std::to_string(x));
  return static_cast<int>(x);
}

// env-step counts, which can exceed int's range
std::int64_t Int64AtLeast(const Ctx& ctx, const YAML::Node& n, const std::string& path,
                          std::int64_t lo, const std::string& note = "") {
  const std::int64_t x = ReadInt(ctx, n, path);
  Require(ctx, n, path, x >= lo, "an integer >= " + std::to_string(lo) + note, std::to_string(x));
  return x;
}

// seeds take the whole unsigned 64-bit range
std::uint64_t ReadSeed(const Ctx& ctx, const YAML::Node& n, const std::string& path) {
  const std::string range = "an integer in [0, 18446744073709551615]";
  if (n.IsScalar()) {
    const std::string& t = n.Scalar();
    std::uint64_t v = 0;
    const auto [end, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
    if (end == t.data() + t.size() && ec == std::errc()) return v;
    if (end == t.data() + t.size() && ec == std::errc::result_out_of_range) {
      ctx.Fail(n, path, "expected " + range + ", got " + Shown(n));
    }
  }
  const std::int64_t s = ReadInt(ctx, n, path);
  Require(ctx, n, path, s >= 0, range, std::to_string(s));
  return static_cast<std::uint64_t>(s);
}

using Handler = std::function<void(const YAML::Node&, const std::string&)>;

// walks a map section: every key must have a handler
void Section(const Ctx& ctx, const YAML::Node& node, const std::string& path,
             const std::vector<std::pair<std::string, Handler>>& fields) {
  if (!node || node.IsNull()) return;
  if (!node.IsMap())
    ctx.Fail(node, path.empty() ? "(top level)" : path, "expected a map, got " + Shown(node));
  std::map<std::string, YAML::Node> seen;
  for (auto it = node.begin(); it != node.end(); ++it) {
    if (!it->first.IsScalar()) {
      ctx.Fail(it->first, path.empty() ? "(top level)" : path,
               "a key must be a plain name, got " + Shown(it->first) + " as a key");
    }
    const std::string key = it->first.Scalar();
    const std::string sub = path.empty() ? key : path + "." + key;
    if (const auto first = seen.find(key); first != seen.end()) {
      const YAML::Mark m = first->second.Mark();
      ctx.Fail(
          it->first, sub,
          "duplicate key" + (m.line >= 0 ? " (first at line " + std::to_string(m.line + 1) + ")"
                                         : std::string()));
    }
    seen.emplace(key, it->first);
    auto f =
        std::find_if(fields.begin(), fields.end(), [&](const auto& p) { return p.first == key; });
    if (f == fields.end()) {
      std::vector<std::string> names;
      for (const auto& p : fields) names.push_back(p.first);
      ctx.Fail(it->first, sub, "unknown key (valid here: " + Choices(names) + ")");
    }
    f->second(it->second, sub);
  }
}

void ReadNet(const Ctx& ctx, const YAML::Node& node, const std::string& path, NetConfig& c) {
  Section(
      ctx, node, path,
      {{"hidden",
        [&](const YAML::Node& n, const std::string& p) {
          if (!n.IsSequence() || n.size() == 0) {
            ctx.Fail(n, p, "expected a non-empty list of layer sizes, got " + Shown(n));
          }
          c.hidden.clear();
          for (std::size_t k = 0; k < n.size(); ++k) {
            c.hidden.push_back(IntAtLeast(ctx, n[k], p + "[" + std::to_string(k) + "]", 1, 65536));
          }
        }},
       {"activation", [&](const YAML::Node& n, const std::string& p) {
          c.activation = ReadChoice(ctx, n, p, {"elu", "tanh", "relu"});
        }}});
}

Config ReadConfig(const Ctx& ctx, const YAML::Node& root) {
  Config c;
  YAML::Node task_node;
  YAML::Node minibatch_node, sigma_min_node, entropy_final_node, init_std_node,
      noise_correlation_node, curriculum_node, ppo_select_node, es_select_node;
  Section(
      ctx, root, "",
      {{"task",
        [&](const YAML::Node& n, const std::string& p) {
          c.task = ReadString(ctx, n, p);
          try {
            FindTask(c.task);
          } catch (const UsageError& e) {
            ctx.Fail(n, p, e.what());
          }
          task_node = n;
        }},
       {"seed", [&](const YAML::Node& n, const std::string& p) { c.seed = ReadSeed(ctx, n, p); }},
       {"threads", [&](const YAML::Node& n,
                       const std::string& p) { c.threads = IntAtLeast(ctx, n, p, 0, 4096); }},
       {"env",
        [&](const YAML::Node& n, const std::string& p) {
          Section(ctx, n, p,
                  {{"num_envs",
                    [&](const YAML::Node& v, const std::string& q) {
                      c.env.num_envs = IntAtLeast(ctx, v, q, 1, 1 << 20);
                    }},
                   {"curriculum_env_steps", [&](const YAML::Node& v, const std::string& q) {
                      c.env.curriculum_env_steps = Int64AtLeast(ctx, v, q, 0);
                      curriculum_node = v;
                    }}});
        }},
       {"budget",
        [&](const YAML::Node& n, const std::string& p) {
          Section(ctx, n, p,
                  {{"total_env_steps",
                    [&](const YAML::Node& v, const std::string& q) {
                      c.budget.total_env_steps = Int64AtLeast(ctx, v, q, 1);
                    }},
                   {"handoff", [&](const YAML::Node& v, const std::string& q) {
                      HandoffConfig& h = c.budget.handoff;
                      Section(ctx, v, q,
                              {{"enabled",
                                [&](const YAML::Node& w, const std::string& r) {
                                  h.enabled = ReadBool(ctx, w, r);
                                }},
                               {"success_rate",
                                [&](const YAML::Node& w, const std::string& r) {
                                  h.success_rate = Unit(ctx, w, r);
                                }},
                               {"eval_success_rate",
                                [&](const YAML::Node& w, const std::string& r) {
                                  h.eval_success_rate = Unit(ctx, w, r);
                                }},
                               {"window",
                                [&](const YAML::Node& w, const std::string& r) {
                                  h.window = IntAtLeast(ctx, w, r, 1);
                                }},
                               {"plateau_iterations",
                                [&](const YAML::Node& w, const std::string& r) {
                                  h.plateau_iterations = IntAtLeast(ctx, w, r, 0);
                                }},
                               {"plateau_env_steps",
                                [&](const YAML::Node& w, const std::string& r) {
                                  h.plateau_env_steps = Int64AtLeast(ctx, w, r, 0, " (0 = off)");
                                }},
                               {"plateau_margin_se",
                                [&](const YAML::Node& w, const std::string& r) {
                                  h.plateau_margin_se = NonNegative(ctx, w, r);
                                }},
                               {"plateau_min_success",
                                [&](const YAML::Node& w, const std::string& r) {
                                  h.plateau_min_success = Unit(ctx, w, r);
                                }},
                               {"max_fraction", [&](const YAML::Node& w, const std::string& r) {
                                  h.max_fraction = HalfOpenUnit(ctx, w, r);
                                }}});
                    }}});
        }},
       {"ppo",
        [&](const YAML::Node& n, const std::string& p) {
          PpoConfig& o = c.ppo;
          Section(
              ctx, n, p,
              {{"steps_per_env",
                [&](const YAML::Node& v, const std::string& q) {
                  o.steps_per_env = IntAtLeast(ctx, v, q, 1, 100000);
                }},
               {"learning_rate",
                [&](const YAML::Node& v, const std::string& q) {
                  o.learning_rate = ReadDouble(ctx, v, q);
                  Require(ctx, v, q, o.learning_rate > 0.0 && o.learning_rate <= 1.0,
                          "a number in (0, 1]", Num(o.learning_rate));
                }},
               {"schedule",
                [&](const YAML::Node& v, const std::string& q) {
                  o.schedule = ReadChoice(ctx, v, q, {"adaptive", "fixed", "linear"});
                }},
               {"desired_kl", [&](const YAML::Node& v,
                                  const std::string& q) { o.desired_kl = Positive(ctx, v, q); }},
               {"gamma",
                [&](const YAML::Node& v, const std::string& q) { o.gamma = Unit(ctx, v, q); }},
               {"lam", [&](const YAML::Node& v, const std::string& q) { o.lam = Unit(ctx, v, q); }},
               {"clip",
                [&](const YAML::Node& v, const std::string& q) { o.clip = Positive(ctx, v, q); }},
               {"value_clip", [&](const YAML::Node& v,
                                  const std::string& q) { o.value_clip = ReadBool(ctx, v, q); }},
               {"entropy_coef",
                [&](const YAML::Node& v, const std::string& q) {
                  o.entropy_coef = NonNegative(ctx, v, q);
                }},
               {"entropy_decay_start",
                [&](const YAML::Node& v, const std::string& q) {
                  o.entropy_decay_start = Int64AtLeast(ctx, v, q, 0);
                }},
               {"entropy_decay_steps",
                [&](const YAML::Node& v, const std::string& q) {
                  o.entropy_decay_steps = Int64AtLeast(ctx, v, q, 0, " (0 = constant)");
                }},
               {"entropy_coef_final",
                [&](const YAML::Node& v, const std::string& q) {
                  o.entropy_coef_final = ReadDouble(ctx, v, q);
                  Require(ctx, v, q, o.entropy_coef_final >= -1.0 && o.entropy_coef_final <= 1.0,
                          "a number in [-1, 1]", Num(o.entropy_coef_final));
                  entropy_final_node = v;
                }},
               {"value_coef", [&](const YAML::Node& v,
                                  const std::string& q) { o.value_coef = NonNegative(ctx, v, q); }},
               {"epochs", [&](const YAML::Node& v,
                              const std::string& q) { o.epochs = IntAtLeast(ctx, v, q, 1, 1000); }},
               {"minibatches",
                [&](const YAML::Node& v, const std::string& q) {
                  o.minibatches = IntAtLeast(ctx, v, q, 1);
                  minibatch_node = v;
                }},
               {"max_grad_norm",
                [&](const YAML::Node& v, const std::string& q) {
                  o.max_grad_norm = Positive(ctx, v, q);
                }},
               {"init_std",
                [&](const YAML::Node& v, const std::string& q) {
                  o.init_std = PerDimension(ctx, v, q, Positive, "a number > 0");
                  if (o.init_std.empty())
                    ctx.Fail(v, q, "expected a number > 0 or a list of them, got an empty list");
                  init_std_node = v;
                }},
               {"noise_correlation",
                [&](const YAML::Node& v, const std::string& q) {
                  o.noise_correlation = PerDimension(ctx, v, q, Unit, "a number in [0, 1]");
                  noise_correlation_node = v;
                }},
               {"normalize_observations",
                [&](const YAML::Node& v, const std::string& q) {
                  o.normalize_observations = ReadBool(ctx, v, q);
                }},
               {"obs_clip", [&](const YAML::Node& v,
                                const std::string& q) { o.obs_clip = Positive(ctx, v, q); }},
               {"actor",
                [&](const YAML::Node& v, const std::string& q) { ReadNet(ctx, v, q, o.actor); }},
               {"critic",
                [&](const YAML::Node& v, const std::string& q) { ReadNet(ctx, v, q, o.critic); }},
               {"checkpoint_every",
                [&](const YAML::Node& v, const std::string& q) {
                  o.checkpoint_every = IntAtLeast(ctx, v, q, 0);
                }},
               {"eval_every",
                [&](const YAML::Node& v, const std::string& q) {
                  o.eval_every = IntAtLeast(ctx, v, q, 0);
                }},
               {"select", [&](const YAML::Node& v, const std::string& q) {
                  o.select = ReadChoice(ctx, v, q, kSelectRules);
                  ppo_select_node = v;
                }}});
        }},
       {"es",
        [&](const YAML::Node& n, const std::string& p) {
          EsConfig& e = c.es;
          Section(
              ctx, n, p,
              {{"method",
                [&](const YAML::Node& v, const std::string& q) {
                  // "triangular", the law's name, is an alias of the method tdes (docs/es.md)
                  e.method = ReadString(ctx, v, q) == "triangular"
                                 ? "tdes"
                                 : ReadChoice(ctx, v, q, kEsMethods);
                }},
               {"beta",
                [&](const YAML::Node& v, const std::string& q) { e.beta = Positive(ctx, v, q); }},
               {"truncated_std",
                [&](const YAML::Node& v, const std::string& q) {
                  e.truncated_std = Positive(ctx, v, q);
                }},
               {"sigma",
                [&](const YAML::Node& v, const std::string& q) { e.sigma = Positive(ctx, v, q); }},
               {"sigma_decay",
                [&](const YAML::Node& v, const std::string& q) {
                  e.sigma_decay = HalfOpenUnit(ctx, v, q);
                }},
               {"sigma_min",
                [&](const YAML::Node& v, const std::string& q) {
                  e.sigma_min = Positive(ctx, v, q);
                  sigma_min_node = v;
                }},
               {"learning_rate",
                [&](const YAML::Node& v, const std::string& q) {
                  e.learning_rate = Positive(ctx, v, q);
                }},
               {"learning_rate_schedule",
                [&](const YAML::Node& v, const std::string& q) {
                  e.learning_rate_schedule = ReadChoice(ctx, v, q, {"constant", "sigma"});
                }},
               {"optimizer",
                [&](const YAML::Node& v, const std::string& q) {
                  e.optimizer = ReadChoice(ctx, v, q, {"sgd", "adam"});
                }},
               {"weight_decay",
                [&](const YAML::Node& v, const std::string& q) {
                  e.weight_decay = NonNegative(ctx, v, q);
                }},
               {"pairs",
                [&](const YAML::Node& v, const std::string& q) {
                  e.pairs = IntAtLeast(ctx, v, q, 1, 1 << 20);
                }},
               {"episodes_per_candidate",
                [&](const YAML::Node& v, const std::string& q) {
                  e.episodes_per_candidate = IntAtLeast(ctx, v, q, 1, 100000);
                }},
               {"action_std", [&](const YAML::Node& v,
                                  const std::string& q) { e.action_std = NonNegative(ctx, v, q); }},
               {"gamma", [&](const YAML::Node& v,
                             const std::string& q) { e.gamma = HalfOpenUnit(ctx, v, q); }},
               {"fitness",
                [&](const YAML::Node& v, const std::string& q) {
                  e.fitness = ReadChoice(ctx, v, q, kEsFitness);
                }},
               {"select",
                [&](const YAML::Node& v, const std::string& q) {
                  e.select = ReadChoice(ctx, v, q, kSelectRules);
                  es_select_node = v;
                }},
               {"eval_every",
                [&](const YAML::Node& v, const std::string& q) {
                  e.eval_every = IntAtLeast(ctx, v, q, 0);
                }},
               {"checkpoint_every", [&](const YAML::Node& v, const std::string& q) {
                  e.checkpoint_every = IntAtLeast(ctx, v, q, 0);
                }}});
        }},
       {"eval", [&](const YAML::Node& n, const std::string& p) {
          Section(ctx, n, p,
                  {{"episodes",
                    [&](const YAML::Node& v, const std::string& q) {
                      c.eval.episodes = IntAtLeast(ctx, v, q, 1, 100000000);
                    }},
                   {"seed", [&](const YAML::Node& v, const std::string& q) {
                      c.eval.seed = ReadSeed(ctx, v, q);
                    }}});
        }}});

  if (c.task.empty()) {
    throw UsageError(ctx.source() +
                     ": task: missing required key (a registered task name, valid: " +
                     Choices(TaskNames()) + ")");
  }
  const std::int64_t batch = static_cast<std::int64_t>(c.env.num_envs) * c.ppo.steps_per_env;
  if (c.ppo.minibatches > batch) {
    ctx.Fail(minibatch_node ? minibatch_node : root, "ppo.minibatches",
             "expected at most env.num_envs x ppo.steps_per_env = " + std::to_string(batch) +
                 ", got " + std::to_string(c.ppo.minibatches));
  }
  if (c.ppo.entropy_coef_final != 0.0 && c.ppo.entropy_decay_steps == 0) {
    ctx.Fail(entropy_final_node, "ppo.entropy_coef_final",
             "expected 0 unless ppo.entropy_decay_steps > 0 (the decay ends at it), got " +
                 Num(c.ppo.entropy_coef_final));
  }
  const TaskSpec& spec = FindTask(c.task).spec;
  if (c.env.curriculum_env_steps > 0 && spec.curriculum.empty()) {
    std::string with;
    for (const TaskEntry& t : Tasks()) {
      if (!t.spec.curriculum.empty()) with += (with.empty() ? "" : ", ") + t.spec.name;
    }
    ctx.Fail(curriculum_node, "env.curriculum_env_steps",
             "expected 0: task '" + c.task + "' has no reward curriculum (tasks with one: " + with +
                 "), got " + std::to_string(c.env.curriculum_env_steps));
  }
  const auto check_per_dimension = [&](const std::vector<double>& v, const YAML::Node& node,
                                       const std::string& path) {
    if (v.size() > 1 && v.size() != static_cast<std::size_t>(spec.action_dim)) {
      ctx.Fail(node, path,
               "expected one value or " + std::to_string(spec.action_dim) + " (" + c.task +
                   "'s action dimension), got " + std::to_string(v.size()));
    }
  };
  check_per_dimension(c.ppo.init_std, init_std_node, "ppo.init_std");
  check_per_dimension(c.ppo.noise_correlation, noise_correlation_node, "ppo.noise_correlation");
  // selection and the plateau handoff read the periodic evaluations
  if (c.ppo.select == "best_validation" && c.ppo.eval_every == 0) {
    ctx.Fail(ppo_select_node, "ppo.select",
             "best_validation selects among the periodic evaluations: set ppo.eval_every > 0");
  }
  if (c.es.select == "best_validation" && c.es.eval_every == 0) {
    ctx.Fail(es_select_node, "es.select",
             "best_validation selects among the center evaluations: set es.eval_every > 0");
  }
  if (c.es.sigma_min > c.es.sigma) {
    ctx.Fail(sigma_min_node ? sigma_min_node : root, "es.sigma_min",
             "expected at most es.sigma = " + Num(c.es.sigma) + ", got " + Num(c.es.sigma_min));
  }
  return c;
}

// "a.b.c=value" -> path and value node, inserted into root (creating maps on the way)
void ApplyOverride(YAML::Node& root, const std::string& text,
                   std::map<std::string, std::string>& where) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0) {
    throw UsageError("--set " + text + ": expected key.path=value");
  }
  const std::string path = text.substr(0, eq);
  const std::string value = text.substr(eq + 1);
  YAML::Node parsed;
  try {
    parsed = YAML::Load(value);
  } catch (const YAML::Exception& e) {
    throw UsageError("--set " + text + ": value is not valid YAML (" + e.msg + ")");
  }
  std::vector<std::string> keys;
  std::stringstream ss(path);
  for (std::string k; std::getline(ss, k, '.');) {
    if (k.empty()) throw UsageError("--set " + text + ": empty key in '" + path + "'");
    keys.push_back(k);
  }
  if (!root.IsMap()) root = YAML::Node(YAML::NodeType::Map);
  std::vector<YAML::Node> chain = {root};
  for (std::size_t i = 0; i + 1 < keys.size(); ++i) {
    YAML::Node child = chain.back()[keys[i]];
    if (!child.IsMap()) {
      if (child.IsDefined() && !child.IsNull()) {
        throw UsageError("--set " + text + ": '" + keys[i] + "' is not a section");
      }
      chain.back()[keys[i]] = YAML::Node(YAML::NodeType::Map);
      child = chain.back()[keys[i]];
    }
    chain.push_back(child);
  }
  chain.back()[keys.back()] = parsed;
  where[path] = text;
}

Config ParseWithOverrides(YAML::Node root, const std::string& source,
                          const std::vector<std::string>& overrides) {
  std::map<std::string, std::string> where;
  for (const auto& o : overrides) ApplyOverride(root, o, where);
  return ReadConfig(Ctx(source, where), root);
}

void Line(std::ostringstream& out, int indent, const std::string& key, const std::string& value) {
  out << std::string(indent, ' ') << key << ": " << value << "\n";
}

std::string Bool(bool b) { return b ? "true" : "false"; }

template <typename T>
std::string List(const std::vector<T>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + Num(v[i]);
  return s + "]";
}

}  // namespace

Config ParseConfig(const std::string& yaml, const std::string& source,
                   const std::vector<std::string>& overrides) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    throw UsageError(source + ":" + std::to_string(e.mark.line + 1) + ":" +
                     std::to_string(e.mark.column + 1) + ": invalid YAML: " + e.msg);
  }
  return ParseWithOverrides(root, source, overrides);
}

Config LoadConfig(const std::filesystem::path& file, const std::vector<std::string>& overrides) {
  RequireRegularFile(file, "config");
  std::ifstream in(file);
  if (!in) throw UsageError(file.string() + ": cannot read config file");
  std::stringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw UsageError(file.string() + ": cannot read config file");
  return ParseConfig(ss.str(), file.string(), overrides);
}

Config OverrideConfig(const Config& base, const std::vector<std::string>& overrides) {
  return ParseWithOverrides(YAML::Load(ConfigToYaml(base)), "(resolved config)", overrides);
}

std::string ConfigToYaml(const Config& c) {
  std::ostringstream o;
  Line(o, 0, "task", c.task);
  Line(o, 0, "seed", std::to_string(c.seed));
  Line(o, 0, "threads", std::to_string(c.threads));
  o << "env:\n";
  Line(o, 2, "num_envs", std::to_string(c.env.num_envs));
  Line(o, 2, "curriculum_env_steps", std::to_string(c.env.curriculum_env_steps));
  o << "budget:\n";
  Line(o, 2, "total_env_steps", std::to_string(c.budget.total_env_steps));
  o << "  handoff:\n";
  const HandoffConfig& h = c.budget.handoff;
  Line(o, 4, "enabled", Bool(h.enabled));
  Line(o, 4, "success_rate", Num(h.success_rate));
  Line(o, 4, "eval_success_rate", Num(h.eval_success_rate));
  Line(o, 4, "window", std::to_string(h.window));
  Line(o, 4, "plateau_iterations", std::to_string(h.plateau_iterations));
  Line(o, 4, "plateau_env_steps", std::to_string(h.plateau_env_steps));
  Line(o, 4, "plateau_margin_se", Num(h.plateau_margin_se));
  Line(o, 4, "plateau_min_success", Num(h.plateau_min_success));
  Line(o, 4, "max_fraction", Num(h.max_fraction));
  const PpoConfig& p = c.ppo;
  o << "ppo:\n";
  Line(o, 2, "steps_per_env", std::to_string(p.steps_per_env));
  Line(o, 2, "learning_rate", Num(p.learning_rate));
  Line(o, 2, "schedule", p.schedule);
  Line(o, 2, "desired_kl", Num(p.desired_kl));
  Line(o, 2, "gamma", Num(p.gamma));
  Line(o, 2, "lam", Num(p.lam));
  Line(o, 2, "clip", Num(p.clip));
  Line(o, 2, "value_clip", Bool(p.value_clip));
  Line(o, 2, "entropy_coef", Num(p.entropy_coef));
  Line(o, 2, "entropy_decay_start", std::to_string(p.entropy_decay_start));
  Line(o, 2, "entropy_decay_steps", std::to_string(p.entropy_decay_steps));
  Line(o, 2, "entropy_coef_final", Num(p.entropy_coef_final));
  Line(o, 2, "value_coef", Num(p.value_coef));
  Line(o, 2, "epochs", std::to_string(p.epochs));
  Line(o, 2, "minibatches", std::to_string(p.minibatches));
  Line(o, 2, "max_grad_norm", Num(p.max_grad_norm));
  Line(o, 2, "init_std", p.init_std.size() == 1 ? Num(p.init_std[0]) : List(p.init_std));
  Line(o, 2, "noise_correlation", List(p.noise_correlation));
  Line(o, 2, "normalize_observations", Bool(p.normalize_observations));
  Line(o, 2, "obs_clip", Num(p.obs_clip));
  Line(o, 2, "actor",
       "{hidden: " + List(p.actor.hidden) + ", activation: " + p.actor.activation + "}");
  Line(o, 2, "critic",
       "{hidden: " + List(p.critic.hidden) + ", activation: " + p.critic.activation + "}");
  Line(o, 2, "checkpoint_every", std::to_string(p.checkpoint_every));
  Line(o, 2, "eval_every", std::to_string(p.eval_every));
  Line(o, 2, "select", p.select);
  const EsConfig& e = c.es;
  o << "es:\n";
  Line(o, 2, "method", e.method);
  Line(o, 2, "beta", Num(e.beta));
  Line(o, 2, "truncated_std", Num(e.truncated_std));
  Line(o, 2, "sigma", Num(e.sigma));
  Line(o, 2, "sigma_decay", Num(e.sigma_decay));
  Line(o, 2, "sigma_min", Num(e.sigma_min));
  Line(o, 2, "learning_rate", Num(e.learning_rate));
  Line(o, 2, "learning_rate_schedule", e.learning_rate_schedule);
  Line(o, 2, "optimizer", e.optimizer);
  Line(o, 2, "weight_decay", Num(e.weight_decay));
  Line(o, 2, "pairs", std::to_string(e.pairs));
  Line(o, 2, "episodes_per_candidate", std::to_string(e.episodes_per_candidate));
  Line(o, 2, "action_std", Num(e.action_std));
  Line(o, 2, "gamma", Num(e.gamma));
  Line(o, 2, "fitness", e.fitness);
  Line(o, 2, "select", e.select);
  Line(o, 2, "eval_every", std::to_string(e.eval_every));
  Line(o, 2, "checkpoint_every", std::to_string(e.checkpoint_every));
  o << "eval:\n";
  Line(o, 2, "episodes", std::to_string(c.eval.episodes));
  Line(o, 2, "seed", std::to_string(c.eval.seed));
  return o.str();
}

nlohmann::json ConfigToJson(const Config& c) {
  const auto net = [](const NetConfig& n) {
    return nlohmann::json{{"hidden", n.hidden}, {"activation", n.activation}};
  };
  const HandoffConfig& h = c.budget.handoff;
  const PpoConfig& p = c.ppo;
  const EsConfig& e = c.es;
  return {
      {"task", c.task},
      {"seed", c.seed},
      {"threads", c.threads},
      {"env", {{"num_envs", c.env.num_envs}, {"curriculum_env_steps", c.env.curriculum_env_steps}}},
      {"budget",
       {{"total_env_steps", c.budget.total_env_steps},
        {"handoff",
         {{"enabled", h.enabled},
          {"success_rate", h.success_rate},
          {"eval_success_rate", h.eval_success_rate},
          {"window", h.window},
          {"plateau_iterations", h.plateau_iterations},
          {"plateau_env_steps", h.plateau_env_steps},
          {"plateau_margin_se", h.plateau_margin_se},
          {"plateau_min_success", h.plateau_min_success},
          {"max_fraction", h.max_fraction}}}}},
      {"ppo",
       {{"steps_per_env", p.steps_per_env},
        {"learning_rate", p.learning_rate},
        {"schedule", p.schedule},
        {"desired_kl", p.desired_kl},
        {"gamma", p.gamma},
        {"lam", p.lam},
        {"clip", p.clip},
        {"value_clip", p.value_clip},
        {"entropy_coef", p.entropy_coef},
        {"entropy_decay_start", p.entropy_decay_start},
        {"entropy_decay_steps", p.entropy_decay_steps},
        {"entropy_coef_final", p.entropy_coef_final},
        {"value_coef", p.value_coef},
        {"epochs", p.epochs},
        {"minibatches", p.minibatches},
        {"max_grad_norm", p.max_grad_norm},
        {"init_std",
         p.init_std.size() == 1 ? nlohmann::json(p.init_std[0]) : nlohmann::json(p.init_std)},
        {"noise_correlation", p.noise_correlation},
        {"normalize_observations", p.normalize_observations},
        {"obs_clip", p.obs_clip},
        {"actor", net(p.actor)},
        {"critic", net(p.critic)},
        {"checkpoint_every", p.checkpoint_every},
        {"eval_every", p.eval_every},
        {"select", p.select}}},
      {"es",
       {{"method", e.method},
        {"beta", e.beta},
        {"truncated_std", e.truncated_std},
        {"sigma", e.sigma},
        {"sigma_decay", e.sigma_decay},
        {"sigma_min", e.sigma_min},
        {"learning_rate", e.learning_rate},
        {"learning_rate_schedule", e.learning_rate_schedule},
        {"optimizer", e.optimizer},
        {"weight_decay", e.weight_decay},
        {"pairs", e.pairs},
        {"episodes_per_candidate", e.episodes_per_candidate},
        {"action_std", e.action_std},
        {"gamma", e.gamma},
        {"fitness", e.fitness},
        {"select", e.select},
        {"eval_every", e.eval_every},
        {"checkpoint_every", e.checkpoint_every}}},
      {"eval", {{"episodes", c.eval.episodes}, {"seed", c.eval.seed}}},
  };
}

Config ConfigFromJson(const nlohmann::json& j, const std::string& source) {
  // JSON is YAML; doubles print in shortest round-trip form, so values come back exactly
  return ParseConfig(j.dump(), source);
}

}  // namespace tdes
