#!/usr/bin/python3
"""tdes figures: PNG and SVG from stats JSON, results CSV, metrics.jsonl and refiner diagnostics.

Needs only Debian's python3-matplotlib and python3-numpy (run with /usr/bin/python3). Every
subcommand writes STEM.png and STEM.svg for its --out STEM; `all` writes every figure whose inputs
are given into --out-dir under fixed names.

  profiles  --stats S.json                 performance profiles with CI bands (paper Fig. 7)
  runs      --results R.csv                per-run success by task and method (Fig. 6)
  curves    --ppo P.jsonl [--es E.jsonl]   learning curves: PPO then ES on one env-step axis,
            (repeat per seed, in order)    one line per seed, the handoff marked
  study-curves --piece DIR (repeat)        two panels per study piece (DIR/pretrain, DIR/<arm>),
                                           pretraining and a zoom on the refinement: a point per
                                           PPO iteration and per ES generation, the validation
                                           evaluations marked apart, and the test successes of
                                           the handoff and of each arm's end
  study-changes --changes C.json          per task, each arm's change of test success from its
                                           handoff: a dot per seed (selected policy; a ring for
                                           the last iterate) and the mean with its interval
  sampler   --draws F --density D ...    sampler histograms over the exact densities (Fig. 4)
  variance  --diagnostic V.json            estimator variance reduction per law (Fig. 5)
  all       --out-dir D [any inputs above]

Input fields read (anything else in a line is ignored):
  stats JSON (tdes-eval stats --json): methods, performance_profile.tau and, per method,
    performance_profile[method].{fraction, ci_low, ci_high}.
  results CSV: task, method, success_rate.
  PPO metrics.jsonl lines: iteration, env_steps (cumulative env steps of the run), and the
    success drawn: eval_success (mean actions on eval seeds, every ppo.eval_every iterations) when
    the run has it, else rolling_success, else success_rate (training episodes; null or absent
    lines are skipped); eval_return / mean_return (optional, lower panel).
  ES metrics.jsonl lines: generation, env_steps (cumulative pipeline env steps: the PPO
    checkpoint's steps plus refinement steps), sigma, center_success and center_return
    (only on generations where the center was evaluated; other lines are skipped).
    The handoff is drawn at the last PPO line at or before the first ES line; PPO lines after it
    (a PPO-only run continuing to the full budget) are drawn faded. An ES run whose first
    env_steps lies before the first PPO line is rejected (stage-local step counts).
  changes JSON (scripts/sweep --study, changes.json): a list of {task, method, n, selected,
    last}, each of selected and last holding per_seed (changes), mean and ci ([low, high] or null).
  sampler draws: one number per line (tdes-refine --sample-noise N), sigma times a base draw u;
    the density of the same config's law (tdes-refine --law-density N, with the same --config and
    --set): format, law, bounded, sigma, x, density. The laws and their densities live in the C++
    code only (lib/tdes/es/perturbation.cc), so a new law needs nothing here.
  variance diagnostic JSON: see docs/stats.md ("The variance diagnostic").
"""

import argparse
import csv
import gzip
import json
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

# the same inputs give the same SVG bytes: fixed element ids
matplotlib.rcParams["svg.hashsalt"] = "tdes"

class InputError(Exception):
    pass


def save(fig, stem):
    d = os.path.dirname(stem)
    if d:
        os.makedirs(d, exist_ok=True)
    fig.savefig(stem + ".png", dpi=120, bbox_inches="tight")
    fig.savefig(stem + ".svg", bbox_inches="tight", metadata={"Date": None})
    plt.close(fig)
    print(f"wrote {stem}.png {stem}.svg")


def read_json(path):
    try:
        with open(path) as f:
            return json.load(f)
    except OSError as e:
        raise InputError(f"cannot read {path}: {e.strerror}")
    except json.JSONDecodeError as e:
        raise InputError(f"{path}:{e.lineno}: not JSON ({e.msg})")


def read_jsonl(path):
    lines = []
    try:
        with (gzip.open(path, "rt") if str(path).endswith(".gz") else open(path)) as f:
            for n, text in enumerate(f, 1):
                if text.strip():
                    try:
                        lines.append((n, json.loads(text)))
                    except json.JSONDecodeError as e:
                        raise InputError(f"{path}:{n}: not JSON ({e.msg})")
    except OSError as e:
        raise InputError(f"cannot read {path}: {e.strerror}")
    return lines


def need(obj, key, where):
    if key not in obj or obj[key] is None:
        raise InputError(f"{where}: missing '{key}'")
    return obj[key]


# --- Fig. 7: performance profiles ----------------------------------------------------------------

def plot_profiles(stats_path, stem):
    s = read_json(stats_path)
    prof = need(s, "performance_profile", stats_path)
    tau = np.array(need(prof, "tau", stats_path + ": performance_profile"))
    methods = s.get("methods") or [k for k in prof if k != "tau"]
    fig, ax = plt.subplots(figsize=(5.5, 4))
    for m in methods:
        p = need(prof, m, stats_path + ": performance_profile")
        line, = ax.plot(tau, p["fraction"], label=m, lw=1.8)
        ax.fill_between(tau, p["ci_low"], p["ci_high"], color=line.get_color(), alpha=0.2, lw=0)
    ax.set_xlabel(r"success rate threshold $\tau$")
    ax.set_ylabel(r"fraction of runs with success $> \tau$")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1.02)
    ax.grid(alpha=0.3)
    conf = s.get("confidence", 0.95)
    ax.set_title(f"Performance profiles ({round(100 * conf)}% bootstrap CIs)")
    ax.legend(loc="lower left")
    save(fig, stem)


# --- Fig. 6: per-run success -----------------------------------------------------------------

def read_results(path):
    data = {}
    try:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            for col in ("task", "method", "success_rate"):
                if col not in (reader.fieldnames or []):
                    raise InputError(f"{path}:1: missing column '{col}'")
            for n, row in enumerate(reader, 2):
                try:
                    v = float(row["success_rate"])
                except (TypeError, ValueError):
                    raise InputError(f"{path}:{n}: success_rate '{row['success_rate']}' "
                                     "is not a number")
                data.setdefault(row["task"], {}).setdefault(row["method"], []).append(v)
    except OSError as e:
        raise InputError(f"cannot read {path}: {e.strerror}")
    if not data:
        raise InputError(f"{path}: no result rows")
    return data


def plot_runs(results_path, stem):
    data = read_results(results_path)
    tasks = list(data)
    methods = []
    for t in tasks:
        for m in data[t]:
            if m not in methods:
                methods.append(m)
    rng = np.random.default_rng(0)  # fixed jitter: the same figure every time
    fig, axes = plt.subplots(1, len(tasks), figsize=(3.2 * len(tasks), 3.6), sharey=True,
                             squeeze=False)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, t in zip(axes[0], tasks):
        for i, m in enumerate(methods):
            v = np.array(data[t].get(m, []))
            if v.size == 0:
                continue
            c = colors[i % len(colors)]
            ax.scatter(i + rng.uniform(-0.15, 0.15, v.size), v, s=18, color=c, alpha=0.8)
            sd = v.std(ddof=1) if v.size > 1 else 0.0
            ax.errorbar(i + 0.3, v.mean(), yerr=sd, fmt="_", color="k", capsize=3, ms=12)
        ax.set_xticks(range(len(methods)))
        ax.set_xticklabels(methods, rotation=30, ha="right")
        ax.set_title(t)
        ax.set_ylim(-0.02, 1.02)
        ax.grid(axis="y", alpha=0.3)
    axes[0][0].set_ylabel("success rate per run")
    fig.suptitle("Per-run success (dots: runs; bar: mean ± std)")
    fig.tight_layout()  # the title clear of the panels' titles
    save(fig, stem)


# --- learning curves -----------------------------------------------------------------------------

def ppo_points(path):
    lines = []
    for n, line in read_jsonl(path):
        where = f"{path}:{n}"
        need(line, "iteration", where)
        need(line, "env_steps", where)
        lines.append(line)
    if not lines:
        raise InputError(f"{path}: no PPO lines")
    # mean-action evaluations are what ES's center evaluations measure; training success otherwise
    if any("eval_success" in line for line in lines):
        return [(line["env_steps"], line["eval_success"], line.get("eval_return"))
                for line in lines if "eval_success" in line]
    key = "rolling_success" if any("rolling_success" in line for line in lines) else "success_rate"
    return [(line["env_steps"], line.get(key), line.get("mean_return")) for line in lines]


def es_points(path):
    pts = []
    for n, line in read_jsonl(path):
        where = f"{path}:{n}"
        need(line, "generation", where)
        steps = need(line, "env_steps", where)
        need(line, "sigma", where)
        pts.append((steps, line.get("center_success"), line.get("center_return")))
    if not pts:
        raise InputError(f"{path}: no ES lines")
    return pts


def plot_curves(ppo_paths, es_paths, labels, stem):
    if not ppo_paths:
        raise InputError("curves needs at least one --ppo metrics.jsonl")
    if es_paths and len(es_paths) != len(ppo_paths):
        raise InputError(f"{len(ppo_paths)} --ppo files but {len(es_paths)} --es files "
                         "(give one ES run per PPO run, in the same order, or none)")
    if labels and len(labels) != len(ppo_paths):
        raise InputError(f"{len(labels)} --label values for {len(ppo_paths)} runs")
    fig, (ax_s, ax_r) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, ppo_path in enumerate(ppo_paths):
        c = colors[k % len(colors)]
        label = labels[k] if labels else f"seed {k}"
        ppo = ppo_points(ppo_path)
        es = es_points(es_paths[k]) if es_paths else []
        handoff = None
        if es:
            if es[0][0] < ppo[0][0]:
                raise InputError(f"{es_paths[k]}: first env_steps {es[0][0]} lies before the PPO "
                                 f"run's first ({ppo[0][0]}); ES env_steps must count the whole "
                                 "pipeline (checkpoint steps plus refinement steps)")
            handoff = max(p[0] for p in ppo if p[0] <= es[0][0])
        before = [p for p in ppo if handoff is None or p[0] <= handoff]
        after = [p for p in ppo if handoff is not None and p[0] >= handoff]
        for ax, i in ((ax_s, 1), (ax_r, 2)):
            xs = [p[0] for p in before if p[i] is not None]
            ys = [p[i] for p in before if p[i] is not None]
            ax.plot(xs, ys, color=c, lw=1.2, label=f"{label} PPO" if i == 1 else None)
            if after:
                xs = [p[0] for p in after if p[i] is not None]
                ys = [p[i] for p in after if p[i] is not None]
                ax.plot(xs, ys, color=c, lw=0.8, alpha=0.3)
            if es:
                xs = [p[0] for p in es if p[i] is not None]
                ys = [p[i] for p in es if p[i] is not None]
                ax.plot(xs, ys, color=c, lw=1.6, ls="--", marker="o", ms=3,
                        label=f"{label} ES (center)" if i == 1 else None)
            if handoff is not None:
                ax.axvline(handoff, color=c, ls=":", lw=1)
    ax_s.set_ylabel("success rate")
    ax_s.set_ylim(-0.02, 1.02)
    ax_r.set_ylabel("return")
    ax_r.set_xlabel("env steps (PPO, then ES refinement)")
    for ax in (ax_s, ax_r):
        ax.grid(alpha=0.3)
    ax_s.legend(fontsize=7, ncol=2)
    ax_s.set_title("Learning curves (dotted: handoff; faded: PPO beyond the handoff)")
    save(fig, stem)


def metrics_file(folder):
    """folder/metrics.jsonl, or the .gz the committed study keeps; None when neither exists."""
    for name in ("metrics.jsonl", "metrics.jsonl.gz"):
        path = os.path.join(folder, name)
        if os.path.exists(path):
            return path
    return None


STUDY_ARMS = (("ppo", "PPO continued"), ("tdes", "TD-ES"), ("gaussian", "Gaussian ES"),
              ("gaussian_matched", "matched Gaussian ES"), ("uniform", "uniform ES"))


def read_test_success(path):
    """success_rate of a tdes-eval policy JSON, or None when the piece has none (a failure)."""
    if not os.path.exists(path):
        return None
    return need(read_json(path), "success_rate", path)


def plot_study_curves(pieces, stem):
    """Two panels per piece. Left, pretraining: PPO's rolling training success at every iteration
    (line) and its validation evaluations (circles), the handoff dotted. Right, refinement, zoomed
    on the handoff: PPO's last stretch before it (its slope at the handoff), then PPO continued
    the same way and each ES arm's center validation (squares) and mean candidate return per
    generation (thin faint line, right axis); the handoff policy's test success (dashed) and each
    arm's test success at its end (filled marker), all on one success axis."""
    if not pieces:
        raise InputError("study-curves needs at least one --piece folder")
    cols = min(2, len(pieces))
    rows = (len(pieces) + cols - 1) // cols
    height = 3.0 * rows
    fig = plt.figure(figsize=(7.6 * cols, height))
    # margins in inches, the same at any number of rows: the title above, the legend below
    grid = fig.add_gridspec(rows, 2 * cols, width_ratios=[1.0, 1.4] * cols, wspace=0.32, hspace=0.6,
                            top=1 - 0.6 / height, bottom=0.55 / height)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    legend = {}

    def ppo(ax, lines, c, label, lw=0.9):
        rolled = [l for l in lines if l.get("rolling_success") is not None]
        ax.plot([l["env_steps"] / 1e6 for l in rolled], [l["rolling_success"] for l in rolled],
                color=c, lw=lw, label=f"{label}: rolling training success")
        ev = [l for l in lines if l.get("eval_success") is not None]
        ax.plot([l["env_steps"] / 1e6 for l in ev], [l["eval_success"] for l in ev], "o", color=c,
                ms=3.5, mfc="none", label=f"{label}: validation")

    for k, piece in enumerate(pieces):
        name = os.path.basename(os.path.normpath(piece))
        pre_ax = fig.add_subplot(grid[k // cols, 2 * (k % cols)])
        ref_ax = fig.add_subplot(grid[k // cols, 2 * (k % cols) + 1], sharey=pre_ax)
        pre = metrics_file(os.path.join(piece, "pretrain"))
        if pre is None:
            raise InputError(f"{piece}/pretrain: no metrics.jsonl(.gz)")
        lines = [line for _, line in read_jsonl(pre)]
        handoff = lines[-1]["env_steps"] if lines else 0
        ppo(pre_ax, lines, "k", "PPO pretraining")
        twin = None
        end = handoff
        finals = []  # (arm's last env step, its test success, color, label)
        for i, (arm, label) in enumerate(STUDY_ARMS):
            path = metrics_file(os.path.join(piece, arm))
            if path is None:
                continue
            c = colors[i % len(colors)]
            arm_lines = [line for _, line in read_jsonl(path) if line["env_steps"] > handoff]
            if arm_lines:
                end = max(end, arm_lines[-1]["env_steps"])
            if arm == "ppo":
                ppo(ref_ax, arm_lines, c, label)
            else:
                ev = [l for l in arm_lines if l.get("center_success") is not None]
                ref_ax.plot([l["env_steps"] / 1e6 for l in ev], [l["center_success"] for l in ev], "s-",
                            color=c, ms=3.5, mfc="none", lw=0.5, label=f"{label}: center validation")
                fit = [(l["env_steps"] / 1e6, l["mean_fitness"]) for l in arm_lines
                       if l.get("mean_fitness") is not None]
                if fit:
                    if twin is None:
                        twin = ref_ax.twinx()
                        twin.set_ylabel("mean candidate return", fontsize=7)
                        twin.tick_params(labelsize=7)
                        # the success axis draws over the returns
                        ref_ax.set_zorder(twin.get_zorder() + 1)
                        ref_ax.patch.set_visible(False)
                    twin.plot([x for x, _ in fit], [f for _, f in fit], color=c, lw=0.5, alpha=0.35)
                    ref_ax.plot([], [], color=c, lw=0.5, alpha=0.35,
                                label=f"{label}: mean candidate return (right)")
            final = read_test_success(os.path.join(piece, arm, "eval.json"))
            if final is not None and arm_lines:
                finals.append((arm_lines[-1]["env_steps"], final, c, label))
        failed = end == handoff  # a pretraining failure: the cap fired, no arm ran
        for ax in (pre_ax, ref_ax):
            ax.grid(alpha=0.3)
            ax.tick_params(labelsize=7)
        pre_ax.axvline(handoff / 1e6, color="grey", ls=":", lw=1)
        if failed:
            ref_ax.text(0.5, 0.5, "not refined\n(pretraining failure)", transform=ref_ax.transAxes,
                        ha="center", va="center", fontsize=8, color="grey")
            ref_ax.tick_params(labelbottom=False)
        else:
            # the zoom starts as far before the handoff as refinement runs after it
            start = handoff - (end - handoff)
            ppo(ref_ax, [l for l in lines if l["env_steps"] >= start], "k", "PPO pretraining")
            ref_ax.axvline(handoff / 1e6, color="grey", ls=":", lw=1)
            # the arms end together: their test markers step right, one marker width apart
            for j, (x, final, c, label) in enumerate(finals):
                ref_ax.plot([(x + j * 0.025 * (end - handoff)) / 1e6], [final], "D", color=c, ms=5,
                            mec="k", mew=0.4, label=f"{label}: test success at its end")
            handoff_test = read_test_success(os.path.join(piece, "pretrain", "handoff-eval.json"))
            if handoff_test is not None:
                ref_ax.hlines(handoff_test, handoff / 1e6, end / 1e6, color="grey", ls="--", lw=0.8,
                              label="handoff policy: test success")
            ref_ax.set_xlim(start / 1e6, (end + (0.03 + 0.025 * len(finals)) * (end - handoff)) / 1e6)
            ref_ax.set_xlabel("env steps (M)", fontsize=7)
            pre_ax.axvspan(start / 1e6, handoff / 1e6, color="grey", alpha=0.12, lw=0)
        pre_ax.set_title(f"{name}: pretraining" + (" (the cap fired)" if failed else ""), fontsize=9)
        ref_ax.set_title(f"{name}: refinement (zoom)", fontsize=9)
        ref_ax.tick_params(labelleft=False)
        if k % cols == 0:
            pre_ax.set_ylabel("success rate", fontsize=8)
        pre_ax.set_ylim(-0.02, 1.02)
        pre_ax.set_xlabel("env steps (M)", fontsize=7)
        for ax in (pre_ax, ref_ax):
            for h, l in zip(*ax.get_legend_handles_labels()):
                legend.setdefault(l, h)
    fig.legend(list(legend.values()), list(legend.keys()), loc="upper center", ncol=4, fontsize=7,
               frameon=False, bbox_to_anchor=(0.5, 0.0))
    fig.suptitle("Learning curves per seed (dotted: handoff; shaded: the stretch the zoom repeats)",
                 fontsize=10, y=1 - 0.15 / height)
    save(fig, stem)


def plot_study_changes(path, stem):
    entries = read_json(path)
    if not isinstance(entries, list) or not entries:
        raise InputError(f"{path}: expected a non-empty list of per-arm changes")
    tasks = []
    for e in entries:
        for key in ("task", "method", "selected", "last"):
            need(e, key, path)
        for key in ("selected", "last"):
            where = f"{path} ({e['task']}, {e['method']}, {key})"
            for field in ("per_seed", "mean"):
                need(e[key], field, where)
            if "ci" not in e[key]:  # null for a single seed
                raise InputError(f"{where}: missing 'ci'")
        if e["task"] not in tasks:
            tasks.append(e["task"])
    rng = np.random.default_rng(0)  # fixed jitter: the same figure every time
    fig, axes = plt.subplots(1, len(tasks), figsize=(3.4 * len(tasks), 3.6), sharey=True,
                             squeeze=False)
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ax, t in zip(axes[0], tasks):
        arms = [e for e in entries if e["task"] == t]
        for i, e in enumerate(arms):
            c = colors[i % len(colors)]
            for key, dx, face in (("selected", -0.12, c), ("last", 0.12, "none")):
                v = np.array(e[key]["per_seed"], dtype=float)
                ax.scatter(i + dx + rng.uniform(-0.06, 0.06, v.size), v, s=16, facecolors=face,
                           edgecolors=c, alpha=0.85)
            sel = e["selected"]
            yerr = None
            if sel["ci"] is not None:
                yerr = [[sel["mean"] - sel["ci"][0]], [sel["ci"][1] - sel["mean"]]]
            ax.errorbar(i + 0.3, sel["mean"], yerr=yerr, fmt="_", color="k", capsize=3, ms=12)
        ax.axhline(0, color="0.5", lw=0.8)
        ax.set_xticks(range(len(arms)))
        ax.set_xticklabels([e["method"] for e in arms], rotation=30, ha="right")
        ax.set_title(t)
        ax.grid(axis="y", alpha=0.3)
    axes[0][0].set_ylabel("test success minus the handoff's")
    fig.suptitle("Change from the handoff per seed (dots: selected; rings: last iterate;\n"
                 "bar: mean of selected with its 95% bootstrap interval)", fontsize=9, y=1.04)
    save(fig, stem)


# --- Fig. 4: sampler histograms --------------------------------------------------------------

def read_draws(path):
    values = []
    try:
        with open(path) as f:
            for n, text in enumerate(f, 1):
                text = text.strip()
                if not text:
                    continue
                try:
                    values.append(float(text))
                except ValueError:
                    raise InputError(f"{path}:{n}: '{text}' is not a number")
    except OSError as e:
        raise InputError(f"cannot read {path}: {e.strerror}")
    if not values:
        raise InputError(f"{path}: no draws")
    return np.array(values)


def read_density(path):
    d = read_json(path)
    if d.get("format") != "tdes-law-density":
        raise InputError(f"{path}: format '{d.get('format')}', expected 'tdes-law-density' "
                         "(tdes-refine --law-density N)")
    x = np.array(need(d, "x", path), dtype=float)
    f = np.array(need(d, "density", path), dtype=float)
    if x.size < 2 or x.size != f.size:
        raise InputError(f"{path}: x and density must be lists of the same length >= 2")
    return need(d, "law", path), bool(need(d, "bounded", path)), float(need(d, "sigma", path)), x, f


def plot_sampler(draw_files, density_files, stem):
    """Each --draws file against the exact density its --density file gives (same order)."""
    if not draw_files:
        raise InputError("sampler needs at least one --draws FILE with its --density FILE")
    if len(draw_files) != len(density_files):
        raise InputError(f"{len(draw_files)} --draws files but {len(density_files)} --density "
                         "files: give one density per draws file, in the same order")
    specs = [(read_draws(dp),) + read_density(fp) + (dp,)
             for dp, fp in zip(draw_files, density_files)]
    cols = min(4, len(specs))
    rows = (len(specs) + cols - 1) // cols
    fig, axes = plt.subplots(rows, cols, figsize=(3.2 * cols, 2.6 * rows), squeeze=False)
    for ax in axes.flat[len(specs):]:
        ax.axis("off")
    for ax, (x, law, bounded, sigma, grid, density, path) in zip(axes.flat, specs):
        if bounded and np.max(np.abs(x)) > sigma * (1 + 1e-9):
            raise InputError(f"{path}: a {law} draw {np.max(np.abs(x)):.6g} exceeds sigma "
                             f"{sigma:g} of its density file (another sigma or law?)")
        half = float(np.max(np.abs(grid)))
        ax.hist(x, bins=60, range=(-half, half), density=True, color="0.75", edgecolor="0.5",
                lw=0.3, label=f"{x.size} draws")
        ax.plot(grid, density, color="C3", lw=1.5, label="exact density")
        ax.set_title(f"{law} (sigma = {sigma:g})", fontsize=10)
        ax.set_xlabel(r"$\sigma u$")
        ax.tick_params(labelsize=7)
    axes.flat[0].legend(fontsize=7)
    fig.suptitle("Perturbation samplers")
    fig.tight_layout()
    save(fig, stem)


# --- Fig. 5: variance reduction ----------------------------------------------------------------

def plot_variance(diag_path, stem):
    d = read_json(diag_path)
    fmt = d.get("format")
    if fmt is not None and fmt != "tdes-variance-diagnostic":
        raise InputError(f"{diag_path}: format '{fmt}', expected 'tdes-variance-diagnostic'")
    laws = need(d, "laws", diag_path)
    names = list(laws)
    vs_g = [100 * need(laws[n], "reduction_vs_gaussian", f"{diag_path}: laws.{n}") for n in names]
    vs_m = [100 * need(laws[n], "reduction_vs_gaussian_matched", f"{diag_path}: laws.{n}")
            for n in names]
    gens = d.get("generations") or []
    fig, axes = plt.subplots(1, 2 if gens else 1, figsize=(11 if gens else 6, 4), squeeze=False)
    ax = axes[0][0]
    x = np.arange(len(names))
    ax.bar(x - 0.2, vs_g, 0.4, label="vs gaussian")
    ax.bar(x + 0.2, vs_m, 0.4, label="vs gaussian_matched")
    for xi, v in zip(x, vs_g):
        ax.annotate(f"{v:.1f}", (xi - 0.2, v), ha="center", va="bottom", fontsize=7)
    ax.axhline(0, color="k", lw=0.8)
    ax.axhline(100 * (1 - 1 / 6), color="0.4", ls=":", lw=1,
               label="1 - 1/6 (scale alone, triangular vs gaussian)")
    ax.set_xticks(x)
    ax.set_xticklabels(names, rotation=30, ha="right")
    ax.set_ylabel("variance reduction (%)")
    ax.set_title("Gradient-estimator variance reduction per law")
    ax.legend(fontsize=7)
    ax.grid(axis="y", alpha=0.3)
    if gens:
        ax = axes[0][1]
        series = {}
        for k, g in enumerate(gens):
            where = f"{diag_path}: generations[{k}]"
            gen = need(g, "generation", where)
            for n, v in need(g, "laws", where).items():
                series.setdefault(n, []).append(
                    (gen, 100 * need(v, "reduction_vs_gaussian", f"{where}.laws.{n}")))
        for n, pts in series.items():
            pts.sort()
            ax.plot([p[0] for p in pts], [p[1] for p in pts], marker="o", ms=3, label=n)
        ax.axhline(0, color="k", lw=0.8)
        ax.set_xlabel("ES generation")
        ax.set_ylabel("variance reduction vs gaussian (%)")
        ax.set_title("Per generation")
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
    fig.tight_layout()
    save(fig, stem)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="plot.py", description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)

    def add_inputs(p, required):
        if "profiles" in required or not required:
            p.add_argument("--stats", required="profiles" in required, help="tdes stats JSON")
        if "runs" in required or not required:
            p.add_argument("--results", required="runs" in required, help="results CSV")
        if "curves" in required or not required:
            p.add_argument("--ppo", action="append", default=[], required="curves" in required,
                           help="PPO metrics.jsonl (repeat per seed)")
            p.add_argument("--es", action="append", default=[],
                           help="ES metrics.jsonl, one per --ppo, same order")
            p.add_argument("--label", action="append", default=[], help="name per run")
        if "sampler" in required or not required:
            p.add_argument("--draws", action="append", default=[],
                           required="sampler" in required, metavar="FILE",
                           help="tdes-refine --sample-noise output of one law (repeat per law)")
            p.add_argument("--density", action="append", default=[], metavar="FILE",
                           help="tdes-refine --law-density output of the same config, one per "
                                "--draws, same order")
        if "study-changes" in required:
            p.add_argument("--changes", required=True, help="a study's changes.json")
        if "study-curves" in required:
            p.add_argument("--piece", action="append", default=[], required=True,
                           help="a study piece folder (holding pretrain/ and the arms)")
        if "variance" in required or not required:
            p.add_argument("--diagnostic", required="variance" in required,
                           help="variance diagnostic JSON")

    for name, help_text in (("profiles", "performance profiles (Fig. 7)"),
                            ("runs", "per-run success by task and method (Fig. 6)"),
                            ("curves", "learning curves, PPO then ES"),
                            ("study-curves", "learning curves of study pieces, one panel each"),
                            ("study-changes", "per-seed change from the handoff by arm"),
                            ("sampler", "sampler histograms over exact densities (Fig. 4)"),
                            ("variance", "variance reduction per law (Fig. 5)")):
        p = sub.add_parser(name, help=help_text)
        add_inputs(p, (name,))
        p.add_argument("--out", required=True, help="output stem: writes STEM.png and STEM.svg")
    p = sub.add_parser("all", help="every figure whose inputs are given")
    add_inputs(p, ())
    p.add_argument("--out-dir", required=True, help="folder for the figures")
    args = ap.parse_args(argv)

    try:
        if args.cmd == "profiles":
            plot_profiles(args.stats, args.out)
        elif args.cmd == "runs":
            plot_runs(args.results, args.out)
        elif args.cmd == "curves":
            plot_curves(args.ppo, args.es, args.label, args.out)
        elif args.cmd == "study-curves":
            plot_study_curves(args.piece, args.out)
        elif args.cmd == "study-changes":
            plot_study_changes(args.changes, args.out)
        elif args.cmd == "sampler":
            plot_sampler(args.draws, args.density, args.out)
        elif args.cmd == "variance":
            plot_variance(args.diagnostic, args.out)
        else:
            d = args.out_dir
            done = 0
            if args.stats:
                plot_profiles(args.stats, os.path.join(d, "performance_profiles"))
                done += 1
            if args.results:
                plot_runs(args.results, os.path.join(d, "per_run_success"))
                done += 1
            if args.ppo:
                plot_curves(args.ppo, args.es, args.label, os.path.join(d, "learning_curves"))
                done += 1
            if args.draws:
                plot_sampler(args.draws, args.density, os.path.join(d, "sampler_histograms"))
                done += 1
            if args.diagnostic:
                plot_variance(args.diagnostic, os.path.join(d, "variance_reduction"))
                done += 1
            if done == 0:
                raise InputError("all: give at least one of --stats, --results, --ppo, --draws, "
                                 "--diagnostic")
    except InputError as e:
        print(f"plot.py: error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
