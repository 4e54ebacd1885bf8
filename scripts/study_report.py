"""The committed study's tables, read from the study folder alone (no run folder needed).

A study folder (docs/results/study/) holds study.json (the protocol: study commit, tasks, seeds,
arms, test episodes, run order) and one folder per piece, <task>/seed<S>/, whose piece.json is
written last by scripts/sweep --study: pretrain/ (summary.json, config.yaml, handoff-eval.json,
handoff-eval-sampled.json, metrics.jsonl.gz) and, for a compared piece, one folder per arm
(summary.json, config.yaml, eval.json, eval-sampled.json, metrics.jsonl.gz). Used by scripts/sweep;
importable for tests.
"""
import csv
import gzip
import json
import math
from pathlib import Path

from refine_experiment import bootstrap_mean_ci, paired_half_width

HANDOFF = "handoff"  # the method name of the handoff policy's rows
COMPARED, FAILURE = "compared", "pretraining_failure"
CAP_REASONS = ("max_fraction", "budget")

COLUMNS = ["task", "method", "seed", "success_rate", "success_rate_sampled", "success_any_rate",
           "mean_return", "change", "change_ci", "change_sampled", "change_sampled_ci",
           "success_rate_last", "change_last", "change_last_ci",
           "env_steps", "refine_env_steps", "eval_episodes", "eval_seed", "select", "select_at",
           "status", "handoff_env_steps", "handoff_stop_reason", "handoff_criterion_fired",
           "handoff_success", "handoff_success_sampled", "source_revision", "build_isa",
           "wall_seconds"]


# results.csv: per task, seed and method (the handoff's row first) its test success with mean and
# with sampled actions, its change from the handoff's with the paired 95% half-width, the last
# iterate's; env_steps (cumulative) and refine_env_steps (past the handoff); the test episodes;
# the selection rule and where it chose; status (compared or pretraining_failure); the handoff's
# env step, what fired, whether the criterion did, its test success both ways; the revision and
# instruction set of the binaries; wall_seconds, the row's own wall time (the handoff's: the
# pretraining's; PPO continued's: what it adds past the handoff, as it resumes the same run).


class StudyError(Exception):
    """A committed study that cannot be reported as it is (one line: what and where)."""


def load(path):
    try:
        return json.load(open(path))
    except (OSError, json.JSONDecodeError) as e:
        raise StudyError(f"cannot read {path}: {e}")


def revision_of(version):
    """'tdes-train 7b411227bb0b (MuJoCo ...)' -> '7b411227bb0b'."""
    parts = (version or "").split()
    return parts[1] if len(parts) > 1 else ""


def isa_of(version):
    mark = "built for "
    return version[version.index(mark) + len(mark):].rstrip(")") if version and mark in version else ""


def same_commit(revision, commit):
    """A clean build of the commit, or exactly the revision the study names (a test's dirty tree)."""
    return bool(revision) and (revision == commit or
                               (not revision.endswith("dirty") and commit.startswith(revision)))


def check_revision(where, revision, commit):
    if not same_commit(revision, commit):
        raise StudyError(f"{where}: made by {revision or 'an unknown revision'}, not by the study "
                         f"commit {commit[:12]}; a study reports one build only")


def collect(study_dir, study):
    """Every row of the committed pieces, in the study's order; refuses a piece from another build."""
    commit = study["study_commit"]
    rows = []
    for task, seed in study["order"]:
        piece_dir = Path(study_dir) / task / f"seed{seed}"
        if not (piece_dir / "piece.json").exists():
            continue
        piece = load(piece_dir / "piece.json")
        version = piece.get("build") or ""
        check_revision(piece_dir / "piece.json", revision_of(version), commit)
        pre = load(piece_dir / "pretrain" / "summary.json")
        check_revision(piece_dir / "pretrain" / "summary.json", pre.get("source_revision"), commit)
        ho = load(piece_dir / "pretrain" / "handoff-eval.json")
        ho_s = load(piece_dir / "pretrain" / "handoff-eval-sampled.json")
        common = {"task": task, "seed": seed, "status": piece["status"],
                  "handoff_env_steps": pre["ppo_env_steps"],
                  "handoff_stop_reason": pre["stop_reason"],
                  "handoff_criterion_fired": int(pre["stop_reason"] not in CAP_REASONS),
                  "handoff_success": ho["success_rate"],
                  "handoff_success_sampled": ho_s["success_rate"],
                  "source_revision": pre["source_revision"], "build_isa": isa_of(version),
                  "eval_episodes": ho["episodes"], "eval_seed": ho["seed"]}
        rows.append({**common, "method": HANDOFF, "success_rate": ho["success_rate"],
                     "success_rate_sampled": ho_s["success_rate"],
                     "success_any_rate": ho["success_any_rate"], "mean_return": ho["mean_return"],
                     "env_steps": pre["ppo_env_steps"], "refine_env_steps": 0,
                     "select": pre["select"]["rule"], "select_at": pre["select"]["iteration"],
                     "wall_seconds": pre["wall_seconds"]})
        for arm in piece["arms"]:
            summary = load(piece_dir / arm / "summary.json")
            check_revision(piece_dir / arm / "summary.json", summary.get("source_revision"), commit)
            ev = load(piece_dir / arm / "eval.json")
            ev_s = load(piece_dir / arm / "eval-sampled.json")
            for e, h in ((ev, ho), (ev_s, ho_s)):
                if (e["seed"], e["episodes"]) != (h["seed"], h["episodes"]):
                    raise StudyError(f"{piece_dir / arm}: evaluated on other episodes than its handoff")
            # the last iterate, where selection returned another one (else it is the final one)
            last_path = piece_dir / arm / "eval-last.json"
            last = load(last_path) if last_path.exists() else ev
            steps = summary.get("ppo_env_steps", 0) + summary.get("es_env_steps", 0)
            sel = summary.get("select", {})
            # PPO continued resumes the pretraining run, whose clock it carries on: its own cost is
            # what it adds to the handoff's
            wall = summary.get("wall_seconds")
            if wall is not None and summary.get("method") == "ppo":
                wall -= pre["wall_seconds"]
            rows.append({**common, "method": arm, "success_rate": ev["success_rate"],
                         "success_rate_sampled": ev_s["success_rate"],
                         "success_any_rate": ev["success_any_rate"], "mean_return": ev["mean_return"],
                         "change": ev["success_rate"] - ho["success_rate"],
                         "change_ci": paired_half_width(ev, ho),
                         "change_sampled": ev_s["success_rate"] - ho_s["success_rate"],
                         "change_sampled_ci": paired_half_width(ev_s, ho_s),
                         "success_rate_last": last["success_rate"],
                         "change_last": last["success_rate"] - ho["success_rate"],
                         "change_last_ci": paired_half_width(last, ho),
                         "env_steps": steps, "refine_env_steps": steps - pre["ppo_env_steps"],
                         "select": sel.get("rule", "last"),
                         "select_at": sel.get("generation", sel.get("iteration", "")),
                         "wall_seconds": "" if wall is None else wall})
    return rows


def fmt(v):
    return f"{v:.6f}" if isinstance(v, float) else str(v)


def write_csv(path, rows, columns):
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns, extrasaction="ignore", lineterminator="\n")
        w.writeheader()
        for r in rows:
            w.writerow({c: fmt(r.get(c, "")) for c in columns})


def write_tables(study_dir, rows):
    """results.csv (every row), results-compared.csv and results-compared-sampled.csv (the arms of
    compared pieces: the inputs of tdes-eval stats, mean-action and sampled success)."""
    study_dir = Path(study_dir)
    write_csv(study_dir / "results.csv", rows, COLUMNS)
    arms = [r for r in rows if r["status"] == COMPARED and r["method"] != HANDOFF]
    write_csv(study_dir / "results-compared.csv", arms, ["task", "method", "seed", "success_rate"])
    write_csv(study_dir / "results-compared-sampled.csv",
              [{**r, "success_rate": r["success_rate_sampled"]} for r in arms],
              ["task", "method", "seed", "success_rate"])
    return arms


def runs_markdown(study, rows):
    """Per task and seed: the handoff (test success both ways, env step, what fired) and each arm's
    change from it with its paired 95% interval; pretraining failures in their own column."""
    methods = study["methods"]
    text = [f"Study commit {study['study_commit'][:12]}; {study['eval']['episodes']} test episodes "
            f"of seed {study['eval']['seed']} per policy. Each arm's success and its change from the "
            "handoff policy on the same episodes (+- 1.96 x the paired SE). Mean actions first, "
            "then sampled actions (the policy's own std).", ""]
    for task in study["tasks"]:
        task_rows = [r for r in rows if r["task"] == task]
        if not task_rows:
            continue
        seeds = sorted({r["seed"] for r in task_rows})
        failures = [r["seed"] for r in task_rows if r["method"] == HANDOFF and r["status"] == FAILURE]
        text += [f"### {task}", "",
                 f"{len(seeds)} seed{'s' if len(seeds) != 1 else ''} committed; pretraining failures (the cap fired before the "
                 f"criterion): {len(failures)}" + (f" (seeds {', '.join(map(str, failures))})"
                                                   if failures else ""), ""]
        for label, key in (("mean actions", ""), ("sampled actions", "_sampled")):
            text += [f"{label}:", "",
                     "| seed | handoff (env steps, fired) | pretraining failure | "
                     + " | ".join(methods) + " |", "|---" * (3 + len(methods)) + "|"]
            for seed in seeds:
                ho = next(r for r in task_rows if r["seed"] == seed and r["method"] == HANDOFF)
                cells = [str(seed), f"{ho['success_rate' + key]:.3f} ({ho['handoff_env_steps'] / 1e6:.2f}M, "
                         f"{ho['handoff_stop_reason']})", "yes" if ho["status"] == FAILURE else ""]
                for m in methods:
                    r = next((r for r in task_rows if r["seed"] == seed and r["method"] == m), None)
                    cells.append("-" if r is None else
                                 f"{r['success_rate' + key]:.3f} ({r['change' + key]:+.3f} +- "
                                 f"{r['change' + key + '_ci']:.3f})")
                text.append("| " + " | ".join(cells) + " |")
            text.append("")
    return "\n".join(text)


# the three changes from the handoff each arm reports: its selected policy with mean actions, the
# same with sampled actions, and its last iterate with mean actions
CHANGES = (("selected", "change"), ("selected_sampled", "change_sampled"), ("last", "change_last"))


def change_summary(study, rows):
    """Per task and arm, over the compared seeds: each seed's change of test success from its own
    handoff (paired: the same handoff policy and the same test episodes) and their mean with a 95%
    percentile-bootstrap interval over seeds (20,000 resamples, seed 0; none for one seed)."""
    out = []
    for task in study["tasks"]:
        for m in study["methods"]:
            arm = [r for r in rows if r["task"] == task and r["method"] == m and r["status"] == COMPARED]
            if not arm:
                continue
            entry = {"task": task, "method": m, "n": len(arm), "seeds": [r["seed"] for r in arm]}
            for name, key in CHANGES:
                values = [r[key] for r in arm]
                mean = sum(values) / len(values)
                ci = list(bootstrap_mean_ci(values)) if len(values) > 1 else None
                entry[name] = {"per_seed": values, "mean": mean, "ci": ci,
                               "raised": sum(v > 0 for v in values), "lowered": sum(v < 0 for v in values)}
            out.append(entry)
    return out


def changes_markdown(study, summary):
    """changes.md: the mean change per task and arm with its interval, selected and last policies."""
    def cell(c):
        ci = "" if c["ci"] is None else f" ({c['ci'][0]:+.3f} to {c['ci'][1]:+.3f})"
        return f"{c['mean']:+.3f}{ci}, {c['raised']} up / {c['lowered']} down"
    text = [f"Study commit {study['study_commit'][:12]}. Change of test success from each seed's own "
            "handoff policy (the same test episodes), averaged over the compared seeds, with a 95% "
            "percentile-bootstrap interval over seeds; then how many seeds it raised and lowered. "
            "Selected: the policy each arm returns (its selection rule); last: its last iterate.", "",
            "| task | arm | seeds | selected, mean actions | selected, sampled actions | last, mean actions |",
            "|---|---|---|---|---|---|"]
    for e in summary:
        text.append(f"| {e['task']} | {METHOD_NAMES.get(e['method'], e['method'])} | {e['n']} | "
                    + " | ".join(cell(e[name]) for name, _ in CHANGES) + " |")
    return "\n".join(text) + "\n"


def pair_differences(study, rows):
    """Per task and pair of arms (each pair once, in the study's arm order), over the seeds where
    both were compared: the per-seed difference of mean-action test success (selected policies,
    the same test episodes), its mean with a 95% percentile-bootstrap interval over seeds, its
    sample SD, and the smallest mean difference the seeds resolve, 2.8 x SD / sqrt(n) (two-sided
    5%, 80% power; none for fewer than two seeds)."""
    out = []
    methods = study["methods"]
    for task in study["tasks"]:
        success = {(r["method"], r["seed"]): r["success_rate"] for r in rows
                   if r["task"] == task and r["status"] == COMPARED and r["method"] != HANDOFF}
        for i, x in enumerate(methods):
            for y in methods[i + 1:]:
                seeds = [s for m, s in success if m == x and (y, s) in success]
                if not seeds:
                    continue
                d = [success[(x, s)] - success[(y, s)] for s in seeds]
                n = len(d)
                mean = sum(d) / n
                sd = math.sqrt(sum((v - mean) ** 2 for v in d) / (n - 1)) if n > 1 else None
                out.append({"task": task, "x": x, "y": y, "n": n, "seeds": seeds, "per_seed": d,
                            "mean": mean, "ci": list(bootstrap_mean_ci(d)) if n > 1 else None,
                            "sd": sd, "resolvable": 2.8 * sd / math.sqrt(n) if n > 1 else None,
                            "x_higher": sum(v > 0 for v in d), "y_higher": sum(v < 0 for v in d)})
    return out


def differences_markdown(study, summary):
    """differences.md: every pair of arms, the mean per-seed difference and what the seeds resolve."""
    text = [f"Study commit {study['study_commit'][:12]}. Difference of mean-action test success "
            "between two arms refined from the same handoff (selected policies, the same test "
            "episodes), per seed, then averaged over seeds with a 95% percentile-bootstrap interval; "
            "its SD over seeds, and the smallest mean difference these seeds resolve, 2.8 x SD / "
            "sqrt(n) (two-sided 5%, 80% power); then on how many seeds each arm was higher.", "",
            "| task | X | Y | seeds | mean X - Y (95% CI) | SD | resolvable | X higher / Y higher |",
            "|---|---|---|---|---|---|---|---|"]
    for e in summary:
        ci = "" if e["ci"] is None else f" ({e['ci'][0]:+.3f} to {e['ci'][1]:+.3f})"
        sd = "-" if e["sd"] is None else f"{e['sd']:.3f}"
        res = "-" if e["resolvable"] is None else f"{e['resolvable']:.3f}"
        text.append(f"| {e['task']} | {METHOD_NAMES.get(e['x'], e['x'])} | {METHOD_NAMES.get(e['y'], e['y'])} "
                    f"| {e['n']} | {e['mean']:+.3f}{ci} | {sd} | {res} | {e['x_higher']} / {e['y_higher']} |")
    return "\n".join(text) + "\n"


# Var(u) of each ES law's base sample (docs/es.md): candidates are theta +- sigma u, so a
# coordinate's perturbation has sd sigma x sqrt(Var(u)), and with rank scores a generation's step
# (es.learning_rate x g, g = 1/(m sigma) sum (s+ - s-) u) scales with sqrt(Var(u)) too
LAW_VARIANCE = {"tdes": 1 / 6, "gaussian": 1.0, "gaussian_matched": 1 / 6, "uniform": 1 / 3}


def step_summary(study_dir, study):
    """Per task and ES arm over the compared seeds: the law's variance, the perturbation's sd per
    coordinate at generation 0 (sigma_0 x sqrt(Var(u))) and the measured step, the L2 norm of the
    center's update per generation (update_norm in metrics.jsonl), averaged over a seed's
    generations, then over seeds (with the seeds' range); path: the sum of a seed's update norms."""
    out = []
    for task in study["tasks"]:
        for m in study["methods"]:
            per_seed = []
            for t, seed in study["order"]:
                arm = Path(study_dir) / t / f"seed{seed}" / m
                if t != task or not (arm.parent / "piece.json").exists() or not arm.is_dir():
                    continue
                law = load(arm / "summary.json").get("method")
                if law not in LAW_VARIANCE:
                    break  # PPO continued, or a law without a fixed variance
                try:
                    with gzip.open(arm / "metrics.jsonl.gz", "rt") as f:
                        gens = [g for g in map(json.loads, f) if "update_norm" in g]
                except (OSError, EOFError, json.JSONDecodeError) as e:
                    raise StudyError(f"cannot read {arm}/metrics.jsonl.gz: {e}")
                if not gens:
                    raise StudyError(f"{arm}/metrics.jsonl.gz: no generation with update_norm")
                norms = [g["update_norm"] for g in gens]
                per_seed.append({"seed": seed, "law": law, "sigma0": gens[0]["sigma"],
                                 "generations": len(gens), "mean_update_norm": sum(norms) / len(norms),
                                 "path": sum(norms)})
            if not per_seed:
                continue
            law = per_seed[0]["law"]
            means = [s["mean_update_norm"] for s in per_seed]
            out.append({"task": task, "method": m, "law": law, "variance": LAW_VARIANCE[law],
                        "n": len(per_seed), "sigma0": per_seed[0]["sigma0"],
                        "perturbation_sd": per_seed[0]["sigma0"] * math.sqrt(LAW_VARIANCE[law]),
                        "mean_update_norm": sum(means) / len(means),
                        "update_norm_range": [min(means), max(means)],
                        "mean_path": sum(s["path"] for s in per_seed) / len(per_seed),
                        "per_seed": per_seed})
    return out


def steps_markdown(study, summary):
    """steps.md: each ES law's effective step, stated (perturbation sd) and measured (update norm)."""
    text = [f"Study commit {study['study_commit'][:12]}. Each ES arm's effective step: its law's "
            "variance Var(u), the perturbation's sd per parameter at generation 0 (sigma_0 x "
            "sqrt(Var(u))), and the measured L2 norm of the center's update per generation "
            "(mean over generations, then over seeds, with the seeds' range), and its sum over the "
            "refinement (path). Equal Var(u) isolates the law's shape from its step size.", "",
            "| task | arm | seeds | Var(u) | perturbation sd | update norm per generation | path |",
            "|---|---|---|---|---|---|---|"]
    for e in summary:
        lo, hi = e["update_norm_range"]
        text.append(f"| {e['task']} | {METHOD_NAMES.get(e['method'], e['method'])} | {e['n']} | "
                    f"{e['variance']:.4f} | {e['perturbation_sd']:.5f} | {e['mean_update_norm']:.3f} "
                    f"({lo:.3f}-{hi:.3f}) | {e['mean_path']:.2f} |")
    return "\n".join(text) + "\n"


# The paper's Tables 2 and 3 (mean-action success, %), printed beside the study's own: "Harnessing
# Bounded-Support Evolution Strategies for Policy Refinement" (arXiv 2511.09923).
PAPER_TASKS = {"lift_cube": "Lift-Cube", "open_drawer": "Open-Drawer", "peg_insert": "Peg-Insert"}
PAPER_TABLE2 = {  # mean ± std over seeds: PPO, Gaussian ES, TD-ES
    "lift_cube": ("75.2% ± 18.8%", "76.0% ± 19.6%", "80.6% ± 15.2%"),
    "open_drawer": ("67.0% ± 31.4%", "75.8% ± 33.2%", "97.8% ± 1.9%"),
    "peg_insert": ("53.8% ± 19.4%", "57.8% ± 15.1%", "72.3% ± 5.7%")}
PAPER_TABLE3 = {  # IQM (95% CI), mean (95% CI), P(improvement vs PPO) (95% CI)
    "ppo": ("67.2% (55.8-77.5%)", "65.3% (56.0-74.6%)", "-"),
    "gaussian": ("73.7% (62.4-83.3%)", "69.9% (60.6-79.1%)", "55.6% (39.6-70.7%)"),
    "tdes": ("85.0% (77.7-91.9%)", "83.6% (78.2-88.9%)", "73.7% (59.4-86.9%)"),
    "gaussian_matched": ("-", "-", "-")}
METHOD_NAMES = {"ppo": "PPO continued", "gaussian": "PPO → Gaussian ES", "tdes": "PPO → TD-ES",
                "gaussian_matched": "PPO → variance-matched Gaussian ES",
                "uniform": "PPO → uniform ES"}


def paper_task(task):
    """The paper's task a study task stands for (lift_cube_rel is a Lift-Cube variant)."""
    return task[:-len("_rel")] if task.endswith("_rel") else task


def pct(v):
    return f"{100 * v:.1f}%"


def headline_markdown(study, stats, label, rows):
    """Tables 2 and 3 in the paper's form from a stats JSON (tdes-eval stats --baseline ppo), the
    paper's figures beside, and each task's pretraining failures (kept out of the comparison): the
    text README and docs/results.md carry, regenerated byte for byte."""
    methods = [m for m in study["methods"] if m in stats["methods"]]
    handoffs = {t: [r for r in rows if r["task"] == t and r["method"] == HANDOFF] for t in study["tasks"]}
    tasks = [t for t in study["tasks"] if handoffs[t]]
    seeds = {t: sum(r["status"] == COMPARED for r in handoffs[t]) for t in tasks}
    head = (f"Study commit {study['study_commit'][:12]}, {label}, seeds compared per task: "
            + ", ".join(f"{t} {seeds[t]}" for t in tasks) + ".")
    t2 = ["| task | seeds compared | pretraining failures | "
          + " | ".join(METHOD_NAMES.get(m, m) for m in methods)
          + " | paper (PPO / Gaussian / TD-ES) |", "|---" * (4 + len(methods)) + "|"]
    for t in tasks:
        failed = [r["seed"] for r in handoffs[t] if r["status"] == FAILURE]
        cells = [f"{len(failed)} of {len(handoffs[t])}"
                 + (f" (seed{'s' if len(failed) > 1 else ''} {', '.join(map(str, sorted(failed)))})"
                    if failed else "")]
        for m in methods:
            c = stats["per_task"].get(t, {}).get(m)
            cells.append("-" if c is None else
                         f"{pct(c['mean'])} ± {pct(c['std'])}" if c["std"] is not None else pct(c["mean"]))
        paper = " / ".join(PAPER_TABLE2[paper_task(t)]) if paper_task(t) in PAPER_TABLE2 else "-"
        t2.append(f"| {t} | {seeds[t]} | " + " | ".join(cells) + f" | {paper} |")
    poi = {(p["x"], p["y"]): p for p in stats["probability_of_improvement"]}
    t3 = ["| method | IQM (95% CI) | mean (95% CI) | P(improvement vs PPO) | paper: IQM / mean / P |",
          "|---|---|---|---|---|"]
    for m in methods:
        a = stats["aggregate"][m]
        p = poi.get((m, "ppo"))
        t3.append(f"| {METHOD_NAMES.get(m, m)} | {pct(a['iqm'])} ({pct(a['iqm_ci'][0])}-{pct(a['iqm_ci'][1])}) "
                  f"| {pct(a['mean'])} ({pct(a['mean_ci'][0])}-{pct(a['mean_ci'][1])}) | "
                  + ("-" if p is None else f"{pct(p['p'])} ({pct(p['ci'][0])}-{pct(p['ci'][1])})")
                  + " | " + " / ".join(PAPER_TABLE3.get(m, ("-", "-", "-"))) + " |")
    return "\n".join([head, "", "Per task (Table 2: mean ± std over seeds):", ""] + t2 +
                     ["", "Aggregate over the tasks (Table 3: 95% stratified-bootstrap CIs):", ""] + t3) + "\n"
