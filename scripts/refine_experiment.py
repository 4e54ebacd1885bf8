#!/usr/bin/python3
"""Refinement experiments from fixed handoff checkpoints: one variant of tdes-refine per folder,
every arm scored against its own handoff policy on the same test episodes.

  scripts/refine_experiment.py --task open_drawer --seeds 100-102 --pretrain runs/pre \\
      --out runs/exp --variants base,fit-success,lr-x4 [-j 2] [--threads N] [--build DIR] [--eval-episodes 200]
  scripts/refine_experiment.py ... --report-only

--pretrain holds one tdes-train run per seed, PRETRAIN/<task>/seed<N>/pretrain (a handoff fired).
Each variant runs scripts/sweep in OUT/<variant> over those checkpoints (linked, never retrained),
with the variant's --set overrides on top of the task's config and of the common settings below;
then the report evaluates both selection rules of each ES run (final.ckpt = the best center on
validation episodes, latest.ckpt = the last center) on the sweep's test episodes and prints, per
variant and seed, the change from the handoff policy with its 95% interval (paired over the
same test episodes: tdes-eval's per-episode outcomes), and per variant the mean change over seeds
with a 95% bootstrap interval over seeds. OUT/report.md holds the tables, OUT/results.csv one row per run and rule.

Variants (the hypotheses of docs/experiments/refinement-*.md; the named ES method unless noted):
"""
import argparse
import csv
import json
import os
import random
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

# every ES variant selects on validation (the report scores both rules from the same run) and
# evaluates its center every 5 generations on eval.episodes validation episodes
COMMON = ["es.select=best_validation", "es.eval_every=5"]
# name: (method, --set overrides, what it tests)
VARIANTS = {
    "base": ("tdes", [], "the task config (--configs) as it stands"),
    "gaussian": ("gaussian", [], "Gaussian ES at the config's settings"),
    "fit-return": ("tdes", ["es.fitness=return"], "H1: undiscounted return"),
    "fit-success": ("tdes", ["es.fitness=success"], "H1: final-step success, ties by return"),
    "p32e4": ("tdes", ["es.episodes_per_candidate=4"], "H2: 32 pairs x 4 episodes"),
    "p128": ("tdes", ["es.pairs=128"], "H2: 128 pairs x 1 episode"),
    "p256": ("tdes", ["es.pairs=256"], "H2: 256 pairs x 1 episode"),
    "lr-x4": ("tdes", ["es.learning_rate*4"], "H3: learning rate x 4"),
    "lr-d4": ("tdes", ["es.learning_rate/4"], "H3: learning rate / 4"),
    "lr-x6": ("tdes", ["es.learning_rate*6"], "H3: learning rate x 6 (the Gaussian's step at TD-ES's law)"),
    "lr-sigma": ("tdes", ["es.learning_rate_schedule=sigma"], "H3: the rate follows sigma"),
    "ret-lr-x4": ("tdes", ["es.fitness=return", "es.learning_rate*4"], "H1 x H3: return fitness at 4x the rate"),
    "succ-lr-x4": ("tdes", ["es.fitness=success", "es.learning_rate*4"], "H1 x H3: success fitness at 4x the rate"),
    "gaussian-ret-lr-x4": ("gaussian", ["es.fitness=return", "es.learning_rate*4"],
                           "the paper's Gaussian ablation at ret-lr-x4's settings"),
    "ppo": ("ppo", ["ppo.select=best_validation"], "PPO continued to the same budget, best validation"),
}
__doc__ += "\n".join(f"  {k:12s} {v[2]}" for k, v in VARIANTS.items()) + "\n"


def read_yaml_value(path, key):
    """The value of a dotted key as the config file sets it (a scaled variant needs it there)."""
    import yaml  # python3-yaml
    value = yaml.safe_load(open(path))
    for part in key.split("."):
        if not isinstance(value, dict) or part not in value:
            print(f"refine_experiment: {path} does not set {key}, which a scaled variant needs", file=sys.stderr)
            sys.exit(2)
        value = value[part]
    return float(value)


def resolve(overrides, config_file):
    out = []
    for o in overrides:
        if "=" not in o and ("*" in o or "/" in o):
            op = "*" if "*" in o else "/"
            key, factor = o.split(op)
            base = read_yaml_value(config_file, key)
            o = f"{key}={base * float(factor) if op == '*' else base / float(factor):.6g}"
        out.append(o)
    return out


def evaluate(build, checkpoint, out_json, seed, episodes, threads):
    # an evaluation without per-episode outcomes (older binaries) is redone: the paired intervals
    # need them
    if out_json.exists():
        ev = json.load(open(out_json))
        if ev["seed"] == seed and ev["episodes"] == episodes and "per_episode" in ev:
            return ev
    subprocess.check_call([str(build / "tdes-eval"), "--log-level", "warn", "policy", "--checkpoint",
                           str(checkpoint), "--seed", str(seed), "--episodes", str(episodes),
                           "--threads", str(threads), "--json", str(out_json)])
    return json.load(open(out_json))


def se(p, n):
    return (max(p * (1 - p), 0.0) / n) ** 0.5


def paired_half_width(arm, handoff):
    """1.96 x the SE of the mean per-episode success difference: both policies ran the same test
    episodes (episode k starts from the same state), so the difference is paired episode by episode."""
    d = [x - y for x, y in zip(arm["per_episode"]["success"], handoff["per_episode"]["success"])]
    n = len(d)
    mean = sum(d) / n
    var = sum((x - mean) ** 2 for x in d) / (n - 1) if n > 1 else 0.0
    return 1.96 * (var / n) ** 0.5


def bootstrap_mean_ci(values, reps=20000, seed=0):
    rng = random.Random(seed)
    n = len(values)
    means = sorted(sum(rng.choice(values) for _ in range(n)) / n for _ in range(reps))
    return means[int(0.025 * reps)], means[int(0.975 * reps) - 1]


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--task", required=True)
    p.add_argument("--seeds", required=True)
    p.add_argument("--pretrain", required=True, help="folder with <task>/seed<N>/pretrain runs")
    p.add_argument("--out", required=True)
    p.add_argument("--variants", required=True, type=lambda s: [v for v in s.split(",") if v])
    p.add_argument("--set", action="append", default=[], metavar="K=V",
                   help="override in every run of every variant (e.g. eval.episodes=100)")
    p.add_argument("-j", "--jobs", type=int, default=1)
    p.add_argument("--threads", type=int, default=0, help="OpenMP threads per run (default: cores / jobs)")
    p.add_argument("--build", default=str(ROOT / "build"))
    p.add_argument("--configs", default=str(ROOT / "configs"))
    p.add_argument("--eval-episodes", type=int, default=200)
    p.add_argument("--eval-seed", type=int, default=2000000)
    p.add_argument("--report-only", action="store_true")
    a = p.parse_args()
    unknown = [v for v in a.variants if v not in VARIANTS]
    if unknown:
        print(f"refine_experiment: unknown variant(s) {', '.join(unknown)}; known: {', '.join(VARIANTS)}",
              file=sys.stderr)
        sys.exit(2)
    seeds = parse_seeds(a.seeds)
    build, out, pretrain = Path(a.build), Path(a.out), Path(a.pretrain)
    config_file = Path(a.configs) / f"{a.task}.yaml"
    for s in seeds:
        if not (pretrain / a.task / f"seed{s}" / "pretrain" / "summary.json").exists():
            print(f"refine_experiment: no finished pretraining run {pretrain / a.task / f'seed{s}' / 'pretrain'}",
                  file=sys.stderr)
            sys.exit(2)
    threads = a.threads if a.threads > 0 else max(1, (os.cpu_count() or 1) // a.jobs)
    if not a.report_only:
        for v in a.variants:
            method, overrides, _ = VARIANTS[v]
            folder = out / v
            for s in seeds:
                link = folder / a.task / f"seed{s}" / "pretrain"
                link.parent.mkdir(parents=True, exist_ok=True)
                if not link.exists():
                    link.symlink_to((pretrain / a.task / f"seed{s}" / "pretrain").resolve())
            sets = (COMMON if method != "ppo" else []) + a.set + resolve(overrides, config_file)
            cmd = [str(ROOT / "scripts" / "sweep"), "--tasks", a.task, "--seeds", a.seeds,
                   "--methods", method, "--out", str(folder), "-j", str(a.jobs), "--threads", str(threads),
                   "--build", str(build),
                   "--configs", a.configs, "--eval-seed", str(a.eval_seed),
                   "--eval-episodes", str(a.eval_episodes)]
            for kv in sets:
                cmd += ["--set", kv]
            print("$ " + " ".join(cmd), flush=True)
            rc = subprocess.call(cmd, stdout=subprocess.DEVNULL)
            if rc != 0:
                sys.exit(rc)
    report(a, seeds, build, out, threads)


def parse_seeds(text):
    seeds = []
    for part in text.split(","):
        if "-" in part:
            lo, hi = part.split("-")
            seeds += range(int(lo), int(hi) + 1)
        elif part:
            seeds.append(int(part))
    return seeds


def report(a, seeds, build, out, threads):
    rows, lines = [], []
    n = a.eval_episodes
    header = ("| variant | rule | " + " | ".join(f"seed {s}" for s in seeds) +
              " | mean change (95% CI over seeds) | below handoff by > 2 SE |")
    lines += [f"Test success (mean actions, {n} episodes of seed {a.eval_seed}) and the change from "
              "the handoff policy on the same episodes; per seed +- 1.96 x the SE of the paired "
              "per-episode difference. Below handoff: a change under -2 binomial SEs of the handoff "
              "rate.", "", header, "|---" * (len(seeds) + 4) + "|"]
    handoff_ev = {}
    for s in seeds:
        folder = Path(a.pretrain) / a.task / f"seed{s}" / "pretrain"
        handoff_ev[s] = evaluate(build, folder / json.load(open(folder / "summary.json"))["checkpoint"],
                                 folder / "handoff-test.json", a.eval_seed, n, threads)
    handoff = {s: ev["success_rate"] for s, ev in handoff_ev.items()}
    handoff_any = {s: ev["success_any_rate"] for s, ev in handoff_ev.items()}
    lines.append("| handoff | | " + " | ".join(f"{handoff[s]:.3f}" for s in seeds) + " | | |")
    for v in a.variants:
        method = VARIANTS[v][0]
        for rule, ckpt in (("best_validation", "final.ckpt"), ("last", "latest.ckpt")):
            if method == "ppo" and rule == "last":
                ckpt = "latest.ckpt"
            cells, changes, below = [], [], 0
            for s in seeds:
                run = out / v / a.task / f"seed{s}" / method
                if not (run / "summary.json").exists():
                    cells.append("-")
                    continue
                ev = evaluate(build, run / "checkpoints" / ckpt, run / f"test-{rule}.json", a.eval_seed, n,
                              threads)
                p, h = ev["success_rate"], handoff[s]
                d = p - h
                half = paired_half_width(ev, handoff_ev[s])
                changes.append(d)
                below += d < -2 * se(h, n)
                cells.append(f"{p:.3f} ({d:+.3f} +- {half:.3f})")
                rows.append({"task": a.task, "variant": v, "method": method, "rule": rule, "seed": s,
                             "handoff_success": h, "success_rate": p,
                             "success_any_rate": ev["success_any_rate"], "mean_return": ev["mean_return"],
                             "eval_episodes": n, "eval_seed": a.eval_seed,
                             "checkpoint": str((run / "checkpoints" / ckpt).relative_to(out))})
            if changes:
                mean = sum(changes) / len(changes)
                lo, hi = bootstrap_mean_ci(changes) if len(changes) > 1 else (mean, mean)
                summary = f"{mean:+.3f} ({lo:+.3f} to {hi:+.3f})"
            else:
                summary = "-"
            lines.append(f"| {v} | {rule} | " + " | ".join(cells) + f" | {summary} | {below} of {len(changes)} |")
    # any-step success of the same episodes: what final-step success loses by the end
    lines += ["", "Any-step success (the task's test at any step of the same episodes).", "",
              "| variant (any step) | rule | " + " | ".join(f"seed {s}" for s in seeds) + " | mean |",
              "|---" * (len(seeds) + 3) + "|",
              "| handoff | | " + " | ".join(f"{handoff_any[s]:.3f}" for s in seeds) +
              f" | {sum(handoff_any.values()) / len(seeds):.3f} |"]
    for v in a.variants:
        for rule in ("best_validation", "last"):
            got = {r["seed"]: r["success_any_rate"] for r in rows if r["variant"] == v and r["rule"] == rule}
            if got:
                cells = [f"{got[s]:.3f}" if s in got else "-" for s in seeds]
                lines.append(f"| {v} | {rule} | " + " | ".join(cells) +
                             f" | {sum(got.values()) / len(got):.3f} |")
    out.mkdir(parents=True, exist_ok=True)
    with open(out / "results.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=list(rows[0].keys()) if rows else ["task"])
        w.writeheader()
        w.writerows(rows)
    (out / "report.md").write_text("\n".join(lines) + "\n")
    print("\n".join(lines))
    # the paper's statistics across seeds, variants as methods, one file per selection rule
    if len(seeds) > 1 and len({r["variant"] for r in rows}) > 1:
        for rule in ("best_validation", "last"):
            table = out / f"results-{rule}.csv"
            with open(table, "w", newline="") as f:
                w = csv.writer(f)
                w.writerow(["task", "method", "seed", "success_rate"])
                for r in rows:
                    if r["rule"] == rule:
                        w.writerow([r["task"], r["variant"], r["seed"], r["success_rate"]])
            baseline = ["--baseline", "ppo"] if "ppo" in a.variants else []
            subprocess.check_call([str(build / "tdes-eval"), "--log-level", "warn", "stats", "--results",
                                   str(table), "--json", str(out / f"stats-{rule}.json"),
                                   "--markdown", str(out / f"stats-{rule}.md"), *baseline],
                                  stdout=subprocess.DEVNULL)
        print(f"stats: {out / 'stats-best_validation.md'}, {out / 'stats-last.md'}")


if __name__ == "__main__":
    main()
