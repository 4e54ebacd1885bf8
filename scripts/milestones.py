#!/usr/bin/python3
"""Env steps and wall time at which PPO runs first reach given success levels (docs/results.md).

  scripts/milestones.py RUN_DIR... [--levels 0.25,0.5,0.75] [--key eval_success|rolling_success]
  scripts/milestones.py RUN_DIR... --time-split
  scripts/milestones.py RUN_DIR... --at 2e6,4e6,8e6

Reads each run's metrics.jsonl (tdes-train) and prints one Markdown row per run: the first
iteration whose success (by default the mean-action eval_success when the run logged it, else the
rolling training success) is at or above each level, as env steps and wall-clock minutes, plus the
last value, the run's total env steps and wall time. "-" means the level was never reached.

--time-split prints instead where each run's wall time went: physics (mj_step and the task code in
VecEnv::Step), policy inference, the rest of the rollout, the PPO update, the periodic evaluations
and everything else (checkpoints, logging, start-up), with the env steps per second of the
physics alone, which is what the rollout's physics rate was with that run's actions and contacts.

--at prints the learning curve at given env-step marks instead: at the first iteration at or past
each mark, the latest logged mean return, action std, rolling training success and mean-action
eval success (iterations without a finished episode or an evaluation log none of their own).
"""
import argparse
import json
import sys
from pathlib import Path


def metrics(run):
    lines = [json.loads(l) for l in open(Path(run) / "metrics.jsonl") if l.strip()]
    if not lines:
        sys.exit(f"milestones: {run}/metrics.jsonl has no lines")
    return lines


def milestones(run, levels, key):
    lines = metrics(run)
    if key is None:
        key = "eval_success" if any("eval_success" in l for l in lines) else "rolling_success"
    points = [(l["env_steps"], l["wall_seconds"], l[key]) for l in lines if l.get(key) is not None]
    cells = []
    for level in levels:
        hit = next((p for p in points if p[2] >= level), None)
        cells.append(f"{hit[0] / 1e6:.2f}M / {hit[1] / 60:.1f} min" if hit else "-")
    last = points[-1][2] if points else float("nan")
    return key, cells, last, lines[-1]["env_steps"], lines[-1]["wall_seconds"]


def time_split(run):
    lines = metrics(run)
    total = lambda k: sum(l.get(k) or 0.0 for l in lines)
    wall = lines[-1]["wall_seconds"]
    physics, inference, collect = total("physics_seconds"), total("inference_seconds"), total("collect_seconds")
    update, evaluation = total("update_seconds"), total("eval_seconds")
    parts = [physics, inference, collect - physics - inference, update, evaluation]
    parts.append(wall - collect - update - evaluation)
    return parts, wall, lines[-1]["env_steps"]


CURVE_FIELDS = ("mean_return", "action_std", "rolling_success", "eval_success")


def curve_at(run, marks):
    """Per mark: (env steps, wall seconds, latest value of each CURVE_FIELDS), or None past the run's end."""
    lines, rows = metrics(run), []
    for mark in marks:
        hit = next((i for i, l in enumerate(lines) if l["env_steps"] >= mark), None)
        if hit is None:
            rows.append(None)
            continue
        seen = lines[hit::-1]
        values = [next((l[k] for l in seen if l.get(k) is not None), None) for k in CURVE_FIELDS]
        rows.append((lines[hit]["env_steps"], lines[hit]["wall_seconds"], values))
    return rows


def numbers(text):
    """argparse type: comma-separated numbers ("0.25,0.5", "2e6,4e6")."""
    try:
        return [float(x) for x in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected comma-separated numbers, got '{text}'")


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("runs", nargs="+", help="tdes-train run folders")
    p.add_argument("--levels", type=numbers, default="0.25,0.5,0.75", help="comma-separated success levels")
    p.add_argument("--key", help="metrics field to threshold (default: eval_success if logged)")
    p.add_argument("--time-split", action="store_true", help="where the wall time went, per run")
    p.add_argument("--at", type=numbers, help="comma-separated env-step marks (e.g. 2e6,4e6): the learning curve there")
    a = p.parse_args()
    if a.at:
        marks = a.at
        print("| run | mark | env steps | wall | return | action std | rolling success | eval success |")
        print("|---" * 8 + "|")
        fmt = lambda v, f: "-" if v is None else format(v, f)
        for run in a.runs:
            for mark, row in zip(marks, curve_at(run, marks)):
                if row is None:
                    print(f"| {run} | {mark / 1e6:g}M | not reached | | | | | |")
                    continue
                steps, wall, (ret, std, rolling, ev) = row
                print(f"| {run} | {mark / 1e6:g}M | {steps / 1e6:.2f}M | {wall / 60:.1f} min | {fmt(ret, '.1f')} | "
                      f"{fmt(std, '.3f')} | {fmt(rolling, '.3f')} | {fmt(ev, '.2f')} |")
        return
    if a.time_split:
        print("| run | wall | physics | inference | rest of rollout | update | evaluations | other | physics env steps/s |")
        print("|---" * 9 + "|")
        for run in a.runs:
            parts, wall, steps = time_split(run)
            cells = " | ".join(f"{x / wall:.1%}" for x in parts)
            print(f"| {run} | {wall / 60:.1f} min | {cells} | {steps / parts[0]:,.0f} |")
        return
    levels = a.levels
    print("| run | measure | " + " | ".join(f"{l:.0%}" for l in levels) + " | last | env steps | wall |")
    print("|---" * (len(levels) + 5) + "|")
    for run in a.runs:
        key, cells, last, steps, wall = milestones(run, levels, a.key)
        print(f"| {run} | {key} | " + " | ".join(cells) +
              f" | {last:.2f} | {steps / 1e6:.2f}M | {wall / 60:.1f} min |")


if __name__ == "__main__":
    main()
