#include "tdes/es/refine_run.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "tdes/core/error.h"
#include "tdes/core/resources.h"
#include "tdes/core/run_folder.h"
#include "tdes/env/registry.h"
#include "tdes/es/policy_fitness.h"
#include "tdes/eval/evaluate.h"
#include "tdes/eval/selection.h"
#include "tdes/nn/policy.h"

namespace tdes {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

std::string Join(const std::vector<int>& v) {
  std::string s = "[";
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
  return s + "]";
}

json NumberOrNull(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

// ckpt: the checkpoint refined; its PPO env steps say which reward PPO ended on (the curriculum)
PolicyFitnessOptions FitnessOptions(const Config& cfg, const Checkpoint& ckpt) {
  PolicyFitnessOptions f;
  f.kind = ParseFitnessKind(cfg.es.fitness);
  f.curriculum = CurriculumActive(cfg, ckpt.env_steps.ppo);
  f.episodes_per_candidate = cfg.es.episodes_per_candidate;
  f.action_std = cfg.es.action_std;
  f.gamma = cfg.es.gamma;
  f.seed = cfg.seed;
  f.threads = cfg.threads;
  return f;
}

json OptimizerStateJson(const EsOptimizer::State& s) {
  return {{"t", s.t}, {"m", ToBinary(s.m)}, {"v", ToBinary(s.v)}};
}

EsOptimizer::State OptimizerStateFromJson(const json& j, const std::string& what) {
  EsOptimizer::State s;
  s.t = j.at("t").get<std::int64_t>();
  s.m = FromBinary(j.at("m"), what + ".m");
  s.v = FromBinary(j.at("v"), what + ".v");
  return s;
}

struct CenterEval {
  double ret = NAN, success = NAN;
  std::int64_t steps = 0;
};

CenterEval EvaluateCenter(const TaskEntry& task, const SharedModel& model, Policy policy,
                          std::span<const double> theta, const Config& cfg, bool curriculum) {
  policy.parameters() =
      Eigen::Map<const Vector>(theta.data(), static_cast<Eigen::Index>(theta.size()));
  EvalOptions options = ValidationEvalOptions(cfg);
  options.curriculum = curriculum;
  const EvalResult r = EvaluateMeanActions(task, model, policy, options);
  return {r.mean_return, r.success_rate, r.env_steps};
}

// The largest of the ranks' stop requests, the same on every rank.
int AgreedStopSignal(Communicator& comm, int local) {
  const std::vector<int> counts(static_cast<std::size_t>(comm.size()), 1);
  std::vector<double> all(counts.size());
  const double mine = local;
  comm.AllGather(std::span<const double>(&mine, 1), counts, all);
  return static_cast<int>(*std::max_element(all.begin(), all.end()));
}

}  // namespace

LawParams LawParamsFromConfig(const Config& cfg) {
  LawParams params;
  params.beta_alpha = cfg.es.beta;
  params.truncated_std = cfg.es.truncated_std;
  return params;
}

RefinerOptions RefinerOptionsFromConfig(const Config& cfg) {
  RefinerOptions o;
  o.law = PerturbationLaw::FromName(cfg.es.method, LawParamsFromConfig(cfg));
  o.seed = cfg.seed;
  o.pairs = cfg.es.pairs;
  o.sigma = cfg.es.sigma;
  o.sigma_decay = cfg.es.sigma_decay;
  o.sigma_min = cfg.es.sigma_min;
  o.optimizer.kind = ParseEsOptimizer(cfg.es.optimizer);
  o.optimizer.learning_rate = cfg.es.learning_rate;
  o.learning_rate_follows_sigma = cfg.es.learning_rate_schedule == "sigma";
  o.optimizer.weight_decay = cfg.es.weight_decay;
  o.threads = cfg.threads;
  ValidateRefinerOptions(o);
  return o;
}

void CheckCheckpointMatchesConfig(const Checkpoint& c, const Config& cfg,
                                  const std::string& source) {
  if (c.task != cfg.task) {
    throw UsageError(source + ": checkpoint is for task '" + c.task + "', the config is for '" +
                     cfg.task + "'");
  }
  std::vector<int> want = {c.obs_dim};
  want.insert(want.end(), cfg.ppo.actor.hidden.begin(), cfg.ppo.actor.hidden.end());
  want.push_back(c.action_dim);
  if (c.actor.sizes != want || c.actor.activation != cfg.ppo.actor.activation) {
    throw UsageError(source + ": checkpoint actor is " + Join(c.actor.sizes) + " " +
                     c.actor.activation + ", the config's ppo.actor is " + Join(want) + " " +
                     cfg.ppo.actor.activation);
  }
}

std::vector<double> SampleNoise(const Config& cfg, std::int64_t n) {
  if (n < 1) throw UsageError("--sample-noise N needs N >= 1, got " + std::to_string(n));
  RequireMemory(8.0 * static_cast<double>(n), "--sample-noise " + std::to_string(n));
  const RefinerOptions o = RefinerOptionsFromConfig(cfg);
  const NoiseGenerator noise(o.seed, o.law);
  std::vector<double> u(static_cast<std::size_t>(n));
  noise.Fill(0, 0, 0, u);
  for (double& x : u) x *= o.sigma;
  return u;
}

RefineResult RunRefinement(const RefineOptions& o) {
  const Config& cfg = o.config;
  Communicator* comm = o.comm;
  LocalCommunicator local;
  if (comm == nullptr) comm = &local;
  const bool root = comm->rank() == 0;
  RunFolderRequest folder_request;
  folder_request.out = o.out;
  folder_request.kind = RunKind::kRefine;
  folder_request.resume = o.resume;
  folder_request.force = o.force;
  folder_request.probe_lock = root;
  CheckRunFolder(folder_request);
  const fs::path ckpt_dir = o.out / "checkpoints";
  const fs::path latest = ckpt_dir / "latest.ckpt";
  const RefinerOptions ropt_base = RefinerOptionsFromConfig(cfg);

  // the parent, and (on resume) the run's own latest checkpoint
  Checkpoint resume_ckpt;
  fs::path from = o.from;
  std::string parent_hash;
  if (o.resume) {
    resume_ckpt = LoadCheckpoint(latest, cfg.task);
    RequireResumableBuild(resume_ckpt, "--resume: " + latest.string());
    if (!resume_ckpt.state.contains("es") || !resume_ckpt.state["es"].is_object()) {
      throw UsageError("--resume: " + latest.string() +
                       " is not a refinement checkpoint (no state.es): resume a tdes-train run "
                       "with tdes-train");
    }
    const json& es = resume_ckpt.state.at("es");
    const fs::path stored_from = es.at("parent_path").get<std::string>();
    parent_hash = es.at("parent_hash").get<std::string>();
    if (from.empty()) from = stored_from;
  }
  if (from.empty()) throw UsageError("--from CKPT is required");
  if (!fs::exists(from)) throw UsageError("--from: " + from.string() + " does not exist");
  folder_request.reads = {from};
  CheckRunFolder(folder_request);
  Checkpoint parent = LoadCheckpoint(from, cfg.task);
  CheckCheckpointMatchesConfig(parent, cfg, from.string());
  const std::string hash = FileHash(from);
  if (o.resume && hash != parent_hash) {
    throw UsageError("--resume: " + from.string() + " is not the checkpoint this run started from");
  }
  parent_hash = hash;

  const std::int64_t parent_steps = parent.env_steps.ppo + parent.env_steps.es;
  RefinerOptions ropt = ropt_base;
  ropt.step_budget = std::max<std::int64_t>(0, cfg.budget.total_env_steps - parent_steps);

  const TaskEntry& task = FindTask(cfg.task);
  const SharedModel model = LoadTaskModel(task);
  Policy policy = PolicyFromCheckpoint(parent);
  policy.normalizer().set_frozen(true);
  const PolicyFitnessOptions fitness_options = FitnessOptions(cfg, parent);
  PolicyFitness fitness(task, model, policy, fitness_options);
  std::vector<double> theta0(policy.parameters().data(),
                             policy.parameters().data() + policy.num_parameters());
  Refiner refiner(ropt, theta0, fitness, comm);
  const bool select_best = cfg.es.select == "best_validation";
  ValidationBest best;  // with select_best: the best center evaluation, saved as best.ckpt
  if (o.resume) {
    const json& es = resume_ckpt.state.at("es");
    RefinerState s;
    s.theta = resume_ckpt.actor.params;
    s.sigma = resume_ckpt.schedule.sigma;
    s.generation = resume_ckpt.schedule.generation;
    s.env_steps = es.at("env_steps").get<std::int64_t>();
    s.optimizer =
        OptimizerStateFromJson(es.at("optimizer"), latest.string() + ": state.es.optimizer");
    refiner.Restore(s);
    if (select_best) best = ValidationBest::FromJson(es.value("select", json(nullptr)));
  }
  MetricsPrefix metrics_prefix;
  if (root && o.resume) {
    metrics_prefix = ReadMetricsPrefix(o.out / "metrics.jsonl", "generation", refiner.generation());
  }

  // every input has validated: the root rank takes the folder
  std::optional<RunFolder> folder;
  std::unique_ptr<RunLogFile> log_file;
  std::ofstream metrics;
  double wall_offset = 0.0;
  if (root) {
    folder.emplace(folder_request, cfg);
    log_file = std::make_unique<RunLogFile>(o.out / "refine.log");
    if (o.resume) {
      WriteFileAtomic(o.out / "metrics.jsonl", metrics_prefix.text);
      wall_offset = metrics_prefix.wall_seconds;
      spdlog::info("resumed {} at generation {} ({} refinement env steps)", latest.string(),
                   refiner.generation(), refiner.env_steps());
    } else {
      spdlog::info(
          "refining {} ({} seed {}) with {}: {} parameters, {} pairs x {} episodes, "
          "refinement budget {} env steps ({} per generation at most)",
          from.string(), cfg.task, cfg.seed, cfg.es.method, theta0.size(), ropt.pairs,
          cfg.es.episodes_per_candidate, ropt.step_budget, refiner.max_generation_steps());
    }
    metrics.open(o.out / "metrics.jsonl", std::ios::app);
    if (!metrics) throw RuntimeError("cannot open " + (o.out / "metrics.jsonl").string());
    folder->Started();
  }
  comm->Barrier();

  RefineResult result;
  const auto save = [&](const fs::path& path) {
    Checkpoint c = parent;
    const RefinerState s = refiner.Save();
    c.actor.params = s.theta;
    c.normalizer.frozen = true;
    const EsOptimizerOptions& oo = ropt.optimizer;
    c.optimizer = {};
    c.optimizer.kind = EsOptimizerName(oo.kind);
    c.optimizer.steps = s.optimizer.t;
    c.optimizer.beta1 = oo.beta1;
    c.optimizer.beta2 = oo.beta2;
    c.optimizer.eps = oo.epsilon;
    c.optimizer.m = s.optimizer.m;
    c.optimizer.v = s.optimizer.v;
    c.schedule.learning_rate = refiner.learning_rate();  // the rate the next generation steps with
    c.schedule.sigma = s.sigma;
    c.schedule.generation = s.generation;
    c.env_steps.ppo = parent.env_steps.ppo;
    c.env_steps.es = parent.env_steps.es + s.env_steps;
    c.config = ConfigToJson(cfg);
    c.source_revision = TDES_SOURCE_REVISION;
    c.lineage = {parent_hash, cfg.es.method, "es"};
    c.state = json::object();
    c.state["es"] = {{"parent_path", fs::absolute(from).string()},
                     {"parent_hash", parent_hash},
                     {"env_steps", s.env_steps},
                     {"optimizer", OptimizerStateJson(s.optimizer)}};
    if (select_best) c.state["es"]["select"] = best.ToJson();
    SaveCheckpoint(c, path);
  };
  // with select_best, a center evaluation that becomes the best is kept as best.ckpt
  const auto offer = [&](const CenterEval& center) {
    if (select_best && best.Offer(center.success, center.ret, refiner.generation())) {
      save(ckpt_dir / "best.ckpt");
    }
  };

  const auto start = Clock::now();
  auto last_print = start;
  const std::int64_t start_steps = refiner.env_steps();
  const int eval_every = cfg.es.eval_every;
  // the starting center competes too, so selection never returns worse than the parent on
  // the validation episodes
  if (root && select_best && best.empty()) {
    const CenterEval center =
        EvaluateCenter(task, model, policy, refiner.theta(), cfg, fitness_options.curriculum);
    spdlog::info("generation {} center: return {} success {}", refiner.generation(), center.ret,
                 center.success);
    offer(center);
  }
  while (refiner.CanStep()) {
    const GenerationResult g = refiner.Step();
    CenterEval center;
    const bool evaluate = eval_every > 0 && (g.generation + 1) % eval_every == 0;
    if (root && evaluate) {
      center =
          EvaluateCenter(task, model, policy, refiner.theta(), cfg, fitness_options.curriculum);
      result.center_return = center.ret;
      result.center_success = center.success;
      offer(center);
    }
    const double wall = wall_offset + std::chrono::duration<double>(Clock::now() - start).count();
    if (root) {
      const json line = {
          {"generation", g.generation},
          {"env_steps", parent_steps + refiner.env_steps()},
          {"es_env_steps", refiner.env_steps()},
          {"generation_env_steps", g.env_steps},
          {"sigma", g.sigma},
          {"learning_rate", g.learning_rate},
          {"mean_fitness", g.mean_fitness},
          {"max_fitness", g.max_fitness},
          {"min_fitness", g.min_fitness},
          {"center_return", evaluate ? NumberOrNull(center.ret) : json(nullptr)},
          {"center_success", evaluate ? NumberOrNull(center.success) : json(nullptr)},
          {"eval_env_steps", center.steps},
          {"gradient_norm", g.gradient_norm},
          {"update_norm", g.update_norm},
          {"near_bound_fraction", g.near_bound_fraction},
          {"generation_seconds", g.wall_seconds},
          {"steps_per_second",
           g.wall_seconds > 0.0 ? static_cast<double>(g.env_steps) / g.wall_seconds : 0.0},
          {"wall_seconds", wall}};
      metrics << line.dump() << "\n";
      metrics.flush();
      if (!metrics) {
        throw RuntimeError("cannot write " + (o.out / "metrics.jsonl").string() + ": " +
                           std::strerror(errno));
      }
      const double elapsed = std::chrono::duration<double>(Clock::now() - start).count();
      const double rate =
          elapsed > 0.0 ? static_cast<double>(refiner.env_steps() - start_steps) / elapsed : 0.0;
      char msg[256];
      std::snprintf(msg, sizeof(msg),
                    "gen %lld  steps %lld/%lld  %.0f steps/s  fitness %.3f [%.3f, %.3f]  "
                    "sigma %.2e  |g| %.3g%s",
                    static_cast<long long>(g.generation),
                    static_cast<long long>(refiner.env_steps()),
                    static_cast<long long>(ropt.step_budget), rate, g.mean_fitness, g.min_fitness,
                    g.max_fitness, g.sigma, g.gradient_norm,
                    evaluate ? ("  center " + std::to_string(center.ret) + " success " +
                                std::to_string(center.success))
                                   .c_str()
                             : "");
      if (o.progress_line) {
        std::fprintf(stdout, "\r%-150s", msg);
        std::fflush(stdout);
      } else if (std::chrono::duration<double>(Clock::now() - last_print).count() >=
                     o.log_every_seconds ||
                 g.generation == 0 || evaluate) {
        spdlog::info("{}", msg);
        last_print = Clock::now();
      }
      const int every = cfg.es.checkpoint_every;
      if (evaluate || (every > 0 && (g.generation + 1) % every == 0)) save(latest);
    }
    const int stop_signal = AgreedStopSignal(*comm, o.stop_requested ? o.stop_requested() : 0);
    if (stop_signal != 0) {
      if (root) {
        save(latest);
        if (o.progress_line) std::fprintf(stdout, "\n");
        spdlog::warn("interrupted after generation {}: wrote {}", g.generation, latest.string());
      }
      // no rank exits (and so makes mpirun end the others) before the checkpoint is written
      comm->Barrier();
      result.interrupted = true;
      result.stop_signal = stop_signal;
      result.generations = refiner.generation();
      result.es_env_steps = refiner.env_steps();
      result.checkpoint = latest;
      return result;
    }
  }
  if (root && o.progress_line) std::fprintf(stdout, "\n");

  // the final center evaluation, if the last generation was not evaluated
  if (root &&
      (eval_every <= 0 || refiner.generation() % eval_every != 0 || refiner.generation() == 0)) {
    const CenterEval center =
        EvaluateCenter(task, model, policy, refiner.theta(), cfg, fitness_options.curriculum);
    result.center_return = center.ret;
    result.center_success = center.success;
    offer(center);
  }
  result.generations = refiner.generation();
  result.es_env_steps = refiner.env_steps();
  result.checkpoint = ckpt_dir / "final.ckpt";
  if (root) {
    save(latest);
    // final.ckpt: the last center, or with es.select = best_validation the best evaluated one
    fs::copy_file(select_best && !best.empty() ? ckpt_dir / "best.ckpt" : latest, result.checkpoint,
                  fs::copy_options::overwrite_existing);
    const double wall = wall_offset + std::chrono::duration<double>(Clock::now() - start).count();
    const json summary = {
        {"task", cfg.task},
        {"seed", cfg.seed},
        {"method", cfg.es.method},
        {"parent_checkpoint", fs::absolute(from).string()},
        {"parent_hash", parent_hash},
        {"generations", result.generations},
        {"ppo_env_steps", parent.env_steps.ppo},
        {"es_env_steps", parent.env_steps.es + result.es_env_steps},
        {"refinement_budget_env_steps", ropt.step_budget},
        {"total_env_steps", cfg.budget.total_env_steps},
        {"final_sigma", refiner.sigma()},
        {"center_return", NumberOrNull(result.center_return)},
        {"center_success", NumberOrNull(result.center_success)},
        {"select",
         {{"rule", cfg.es.select},
          {"generation", select_best && !best.empty() ? best.at() : result.generations},
          {"validation_success",
           select_best && !best.empty() ? NumberOrNull(best.success()) : json(nullptr)},
          {"validation_return",
           select_best && !best.empty() ? NumberOrNull(best.ret()) : json(nullptr)}}},
        {"fitness", cfg.es.fitness},
        {"wall_seconds", wall},
        {"checkpoint", fs::relative(result.checkpoint, o.out).string()},
        {"source_revision", TDES_SOURCE_REVISION},
    };
    WriteFileAtomic(o.out / "summary.json", summary.dump(2) + "\n");
    spdlog::info(
        "refinement stopped after {} generations, {} env steps; center return {} "
        "success {}: {}",
        result.generations, result.es_env_steps, result.center_return, result.center_success,
        result.checkpoint.string());
  }
  comm->Barrier();
  return result;
}

json DiagnoseVariance(const Config& cfg, const Checkpoint& ckpt, const std::string& name,
                      int estimates) {
  if (estimates < 2) {
    throw UsageError("--diagnose-variance K needs K >= 2, got " + std::to_string(estimates));
  }
  CheckCheckpointMatchesConfig(ckpt, cfg, name);
  RequireMemory(8.0 * estimates * static_cast<double>(ckpt.actor.params.size()),
                "--diagnose-variance " + std::to_string(estimates) + " (estimates of " +
                    std::to_string(ckpt.actor.params.size()) + " parameters)");
  const RefinerOptions base = RefinerOptionsFromConfig(cfg);
  const TaskEntry& task = FindTask(cfg.task);
  const SharedModel model = LoadTaskModel(task);
  Policy policy = PolicyFromCheckpoint(ckpt);
  policy.normalizer().set_frozen(true);
  PolicyFitness fitness(task, model, policy, FitnessOptions(cfg, ckpt));
  const std::vector<double> theta(policy.parameters().data(),
                                  policy.parameters().data() + policy.num_parameters());
  const std::size_t d = theta.size();
  const int m = base.pairs;

  json laws = json::object();
  std::map<std::string, double> mean_variance;
  std::vector<double> fit(2 * m), scores(2 * m), w(m);
  std::vector<std::vector<double>> g(estimates, std::vector<double>(d));
  for (const std::string& law_name : PerturbationLaw::Names()) {
    const NoiseGenerator noise(base.seed,
                               PerturbationLaw::FromName(law_name, LawParamsFromConfig(cfg)));
    for (int k = 0; k < estimates; ++k) {
      Population pop{&noise, static_cast<std::uint64_t>(k), theta, base.sigma, m};
      fitness.Evaluate(pop, 0, 2 * m, fit);
      CenteredRanks(fit, scores);
      PairWeights(scores, w);
      EstimateGradient(noise, pop.generation, w, base.sigma, g[k], base.threads);
    }
    // per-coordinate variance over the K estimates (ddof 1), averaged over coordinates
    double var_sum = 0.0;
    for (std::size_t j = 0; j < d; ++j) {
      double mean = 0.0;
      for (int k = 0; k < estimates; ++k) mean += g[k][j];
      mean /= estimates;
      double v = 0.0;
      for (int k = 0; k < estimates; ++k) v += (g[k][j] - mean) * (g[k][j] - mean);
      var_sum += v / (estimates - 1);
    }
    double cos_sum = 0.0;
    int cos_n = 0;
    for (int a = 0; a < estimates; ++a) {
      for (int b = a + 1; b < estimates; ++b) {
        cos_sum += Cosine(g[a], g[b]);
        ++cos_n;
      }
    }
    mean_variance[law_name] = var_sum / static_cast<double>(d);
    laws[law_name] = {{"mean_variance", mean_variance[law_name]},
                      {"cosine", cos_sum / cos_n},
                      {"mean_gradient_norm", [&] {
                         double s = 0.0;
                         for (const auto& e : g) s += Norm(e);
                         return s / estimates;
                       }()}};
  }
  for (auto& [law_name, entry] : laws.items()) {
    const double v = mean_variance[law_name];
    entry["reduction_vs_gaussian"] = 1.0 - v / mean_variance["gaussian"];
    entry["reduction_vs_gaussian_matched"] = 1.0 - v / mean_variance["gaussian_matched"];
  }
  return {{"format", "tdes-variance-diagnostic"},
          {"task", cfg.task},
          {"checkpoint", name},
          {"sigma", base.sigma},
          {"pairs", m},
          {"estimates", estimates},
          {"parameters", d},
          {"fitness_shaping", "centered_ranks"},
          {"episodes_per_candidate", cfg.es.episodes_per_candidate},
          {"action_std", cfg.es.action_std},
          {"beta_alpha", cfg.es.beta},
          {"truncated_std", cfg.es.truncated_std},
          {"laws", laws}};
}

}  // namespace tdes
