#include "tdes/es/policy_fitness.h"

#include <omp.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "tdes/core/error.h"
#include "tdes/core/resources.h"

namespace tdes {

struct PolicyFitness::Worker {
  std::unique_ptr<MjEnv> env;
  Policy policy, minus;  // the pair's two candidates (policy alone for one parameter vector)
  PolicyBuffers buffers;
  RowMatrix obs, action;
};

FitnessKind ParseFitnessKind(const std::string& name) {
  if (name == "discounted_return") return FitnessKind::kDiscountedReturn;
  if (name == "return") return FitnessKind::kReturn;
  if (name == "success") return FitnessKind::kSuccess;
  throw UsageError("es.fitness: expected discounted_return, return or success, got '" + name + "'");
}

PolicyFitness::PolicyFitness(const TaskEntry& task, SharedModel model, const Policy& policy,
                             PolicyFitnessOptions options)
    : spec_(task.spec), options_(options) {
  if (options_.episodes_per_candidate < 1) {
    throw UsageError("es.episodes_per_candidate must be >= 1, got " +
                     std::to_string(options_.episodes_per_candidate));
  }
  if (!(options_.action_std >= 0.0)) throw UsageError("es.action_std must be >= 0");
  if (policy.obs_dim() != spec_.obs_dim || policy.action_dim() != spec_.action_dim) {
    throw UsageError("policy is " + std::to_string(policy.obs_dim()) + " -> " +
                     std::to_string(policy.action_dim()) + " but task " + spec_.name + " is " +
                     std::to_string(spec_.obs_dim) + " -> " + std::to_string(spec_.action_dim));
  }
  const int threads = options_.threads > 0 ? options_.threads : omp_get_max_threads();
  options_.threads = threads;
  // each thread perturbs its own two copies of the policy (theta + eps and theta - eps)
  RequireMemory(2.0 * threads * 8.0 * static_cast<double>(policy.num_parameters()),
                "ES with " + std::to_string(threads) + " threads (two copies of the " +
                    std::to_string(policy.num_parameters()) + "-parameter policy each)");
  for (int i = 0; i < threads; ++i) {
    auto w = std::make_unique<Worker>();
    w->env = task.make(model);
    w->env->set_curriculum(options_.curriculum);
    w->policy = policy;
    w->minus = policy;
    w->obs = RowMatrix::Zero(1, spec_.obs_dim);
    w->action = RowMatrix::Zero(1, spec_.action_dim);
    workers_.push_back(std::move(w));
  }
}

PolicyFitness::~PolicyFitness() = default;

std::int64_t PolicyFitness::MaxSteps(int candidates) const {
  return static_cast<std::int64_t>(candidates) * options_.episodes_per_candidate *
         spec_.episode_steps;
}

PolicyFitness::Episode PolicyFitness::RunEpisode(Worker& w, Policy& policy,
                                                 std::uint64_t generation, int episode) const {
  // the episode's key is shared by every candidate of the generation (common random numbers)
  const std::uint64_t gen_key = StreamSeed(options_.seed, Stream::kEsActions, generation);
  w.env->Seed(StreamSeed(gen_key, Stream::kEnv, static_cast<std::uint64_t>(episode)));
  Rng action_rng(gen_key, Stream::kEsActions, static_cast<std::uint64_t>(episode));
  w.env->Reset();
  const auto od = static_cast<std::size_t>(spec_.obs_dim);
  const auto ad = static_cast<std::size_t>(spec_.action_dim);
  const double gamma = options_.kind == FitnessKind::kDiscountedReturn ? options_.gamma : 1.0;
  double discount = 1.0;
  Episode e;
  for (;;) {
    w.env->Observe({w.obs.data(), od});
    policy.Sample(w.obs, w.action, action_rng, w.buffers, options_.action_std);
    const StepOutcome out = w.env->Step({w.action.data(), ad});
    ++e.steps;
    if (out.unstable) break;  // an exploded episode ends unsuccessful
    e.ret += discount * out.reward;
    discount *= gamma;
    if (out.terminated || out.truncated) {
      e.success = out.success;
      break;
    }
  }
  return e;
}

double PolicyFitness::Fitness(std::span<const Episode> episodes) const {
  const double n = static_cast<double>(episodes.size());
  double ret = 0.0, success = 0.0;
  for (const Episode& e : episodes) {
    ret += e.ret;
    success += e.success ? 1.0 : 0.0;
  }
  ret /= n;
  if (options_.kind != FitnessKind::kSuccess) return ret;
  // ranks compare success first: the tie-break term stays below half of one episode's 1 / n
  constexpr double kPi = 3.14159265358979323846;
  return success / n + (0.5 + std::atan(ret) / kPi) / (2.0 * n);
}

std::int64_t PolicyFitness::Evaluate(const Population& pop, int begin, int end,
                                     std::span<double> fitness) {
  const int e_count = options_.episodes_per_candidate;
  // work items are (pair, episode): a worker builds both candidates of a pair from one pass
  // over its noise and runs episode e of each, so u_i is generated once per worker and pair
  const int first_pair = begin / 2;
  const int pair_end = (end + 1) / 2;
  const int items = (pair_end - first_pair) * e_count;
  episodes_.assign(static_cast<std::size_t>(end - begin) * e_count, Episode{});
  const int threads = std::min(options_.threads, std::max(items, 1));
  const auto dim = static_cast<std::size_t>(workers_[0]->policy.num_parameters());
#pragma omp parallel num_threads(threads)
  {
    Worker& w = *workers_[omp_get_thread_num()];
    int loaded = -1;
#pragma omp for schedule(dynamic, 1)
    for (int k = 0; k < items; ++k) {
      const int i = first_pair + k / e_count;
      const int e = k % e_count;
      if (i != loaded) {
        pop.Pair(i, {w.policy.parameters().data(), dim}, {w.minus.parameters().data(), dim});
        loaded = i;
      }
      for (int c = 2 * i; c < 2 * i + 2; ++c) {
        if (c < begin || c >= end) continue;
        const std::size_t slot = static_cast<std::size_t>(c - begin) * e_count + e;
        episodes_[slot] = RunEpisode(w, c % 2 == 0 ? w.policy : w.minus, pop.generation, e);
      }
    }
  }
  std::int64_t total = 0;
  for (const Episode& e : episodes_) total += e.steps;
  for (int c = begin; c < end; ++c) {
    const auto first = static_cast<std::size_t>(c - begin) * e_count;
    fitness[c - begin] = Fitness(std::span<const Episode>(episodes_).subspan(first, e_count));
  }
  return total;
}

double PolicyFitness::EvaluateParameters(std::span<const double> params, std::uint64_t generation) {
  Worker& w = *workers_[0];
  w.policy.parameters() =
      Eigen::Map<const Vector>(params.data(), static_cast<Eigen::Index>(params.size()));
  std::vector<Episode> episodes;
  for (int e = 0; e < options_.episodes_per_candidate; ++e) {
    episodes.push_back(RunEpisode(w, w.policy, generation, e));
  }
  return Fitness(episodes);
}

}  // namespace tdes
