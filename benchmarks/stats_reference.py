#!/usr/bin/python3
"""NumPy/SciPy reference for `tdes-eval stats`: the same statistics and the same bootstrap.

Point estimates use the functions rliable calls (scipy.stats.trim_mean, scipy.stats.mannwhitneyu,
np.percentile, np.linspace), so they must match tdes to rounding. The bootstrap is the same
stratified scheme (every method resampled independently within every task, one resample of
every method per rep for all statistics, percentile intervals as arch computes them), vectorized
over reps with NumPy's generator; its intervals agree with tdes up to Monte Carlo error, since the
random streams differ.

Uses only Debian's python3-numpy and python3-scipy (run with /usr/bin/python3).

  # time both on the benchmark shape (3 tasks x 4 methods x 9 seeds, 50000 reps) and compare
  /usr/bin/python3 benchmarks/stats_reference.py --synthetic 3x4x9 --reps 50000 \\
      --tdes-eval build/tdes-eval
  # reference numbers for a results file, checked against a tdes stats JSON
  /usr/bin/python3 benchmarks/stats_reference.py --results R.csv --compare stats.json
  # also time rliable's per-rep style (SciPy calls in a Python loop) on a few reps, extrapolated
  /usr/bin/python3 benchmarks/stats_reference.py --synthetic 3x4x9 --rliable-reps 200
"""

import argparse
import csv
import json
import os
import resource
import subprocess
import sys
import tempfile
import time

import numpy as np
import scipy.stats


def load_results(path):
    """task -> method -> list of success rates, in file order (no validation: tdes does it)."""
    data = {}
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            data.setdefault(row["task"], {}).setdefault(row["method"], []).append(
                float(row["success_rate"]))
    return {t: {m: np.array(v) for m, v in ms.items()} for t, ms in data.items()}


def synthetic(tasks, methods, seeds):
    """The benchmark table, the same integer formula as benchmarks/stats_benchmark.cc."""
    data = {}
    for t in range(tasks):
        for m in range(methods):
            xs = [(30 + (t * 53 + m * 31 + s * 17 + s * s * 7) % 41 + 8 * m) / 100.0
                  for s in range(seeds)]
            data.setdefault(f"task{t}", {})[f"method{m}"] = np.array(xs)
    return data


def write_csv(data, path):
    with open(path, "w") as f:
        f.write("task,method,seed,success_rate\n")
        for t, ms in data.items():
            for m, xs in ms.items():
                for s, x in enumerate(xs):
                    f.write(f"{t},{m},{s},{x!r}\n")


def poi_point(x, y):
    """rliable's probability_of_improvement for one task."""
    if np.array_equal(x, y):
        return 0.5
    u = scipy.stats.mannwhitneyu(x, y, alternative="greater").statistic
    return u / (len(x) * len(y))


def pairs_for(methods, baseline):
    if baseline:
        return [(x, baseline) for x in methods if x != baseline]
    return [(x, y) for x in methods for y in methods if x != y]


def point_estimates(data, baseline, taus):
    tasks = list(data)
    methods = list(data[tasks[0]])
    out = {"per_task": {}, "aggregate": {}, "probability_of_improvement": [],
           "performance_profile": {"tau": taus.tolist()}}
    for t in tasks:
        out["per_task"][t] = {}
        for m in methods:
            x = data[t][m]
            out["per_task"][t][m] = {
                "n": len(x), "mean": float(np.mean(x)),
                "std": float(np.std(x, ddof=1)) if len(x) > 1 else None,
                "min": float(np.min(x)), "max": float(np.max(x)),
                "p5": float(np.percentile(x, 5)), "p95": float(np.percentile(x, 95))}
    for m in methods:
        pooled = np.concatenate([data[t][m] for t in tasks])
        means = np.array([np.mean(data[t][m]) for t in tasks])
        out["aggregate"][m] = {
            "iqm": float(scipy.stats.trim_mean(pooled, 0.25)),
            "mean": float(np.mean(means)), "median": float(np.median(means)),
            "optimality_gap": float(1.0 - np.mean(np.minimum(pooled, 1.0)))}
        out["performance_profile"][m] = {
            "fraction": [float(np.mean(pooled > tau)) for tau in taus]}
    for x, y in pairs_for(methods, baseline):
        p = np.mean([poi_point(data[t][x], data[t][y]) for t in tasks])
        out["probability_of_improvement"].append({"x": x, "y": y, "p": float(p)})
    return out


def resample(rng, values, reps):
    """(reps, n) stratified resample of one task's runs."""
    n = len(values)
    return values[rng.integers(0, n, size=(reps, n))]


def percentile_ci(values, confidence):
    tail = (1.0 - confidence) / 2.0
    lo, hi = np.percentile(values, [100 * tail, 100 * (1 - tail)], axis=0)
    return lo, hi


def bootstrap(data, baseline, reps, profile_reps, seed, confidence, taus, chunk=10000):
    """Vectorized stratified bootstrap; returns the CIs in the layout of the tdes JSON."""
    rng = np.random.default_rng(seed)
    tasks = list(data)
    methods = list(data[tasks[0]])
    pairs = pairs_for(methods, baseline)
    agg = {m: {k: [] for k in ("iqm", "mean", "median", "optimality_gap")} for m in methods}
    poi = {p: [] for p in pairs}
    done = 0
    while done < reps:
        r = min(chunk, reps - done)
        samples = {m: [resample(rng, data[t][m], r) for t in tasks] for m in methods}
        for m in methods:
            pooled = np.sort(np.concatenate(samples[m], axis=1), axis=1)
            n = pooled.shape[1]
            cut = int(0.25 * n)
            means = np.stack([s.mean(axis=1) for s in samples[m]], axis=1)
            agg[m]["iqm"].append(pooled[:, cut:n - cut].mean(axis=1))
            agg[m]["mean"].append(means.mean(axis=1))
            agg[m]["median"].append(np.median(means, axis=1))
            agg[m]["optimality_gap"].append(1.0 - np.minimum(pooled, 1.0).mean(axis=1))
        for x, y in pairs:
            per_task = []
            for k in range(len(tasks)):
                a = samples[x][k][:, :, None]
                b = samples[y][k][:, None, :]
                u = (a > b).sum(axis=(1, 2)) + 0.5 * (a == b).sum(axis=(1, 2))
                per_task.append(u / (a.shape[1] * b.shape[2]))
            poi[(x, y)].append(np.mean(per_task, axis=0))
        done += r
    out = {"aggregate": {}, "probability_of_improvement": [], "performance_profile": {}}
    for m in methods:
        out["aggregate"][m] = {}
        for k, chunks in agg[m].items():
            lo, hi = percentile_ci(np.concatenate(chunks), confidence)
            out["aggregate"][m][k + "_ci"] = [float(lo), float(hi)]
    for (x, y), chunks in poi.items():
        lo, hi = percentile_ci(np.concatenate(chunks), confidence)
        out["probability_of_improvement"].append({"x": x, "y": y, "ci": [float(lo), float(hi)]})
    for m in methods:
        pooled = np.concatenate([resample(rng, data[t][m], profile_reps) for t in tasks], axis=1)
        frac = (pooled[:, :, None] > taus[None, None, :]).mean(axis=1)
        lo, hi = percentile_ci(frac, confidence)
        out["performance_profile"][m] = {"ci_low": lo.tolist(), "ci_high": hi.tolist()}
    return out


def rliable_style_seconds(data, baseline, reps, seed):
    """Seconds for `reps` reps the way rliable runs them: per rep, per statistic, SciPy calls."""
    rng = np.random.default_rng(seed)
    tasks = list(data)
    methods = list(data[tasks[0]])
    pairs = pairs_for(methods, baseline)
    start = time.process_time()
    for _ in range(reps):
        for m in methods:
            s = [resample(rng, data[t][m], 1)[0] for t in tasks]
            pooled = np.concatenate(s)
            means = np.array([np.mean(v) for v in s])
            scipy.stats.trim_mean(pooled, 0.25)
            np.mean(means)
            np.median(means)
            1.0 - np.mean(np.minimum(pooled, 1.0))
        for x, y in pairs:
            np.mean([poi_point(resample(rng, data[t][x], 1)[0], resample(rng, data[t][y], 1)[0])
                     for t in tasks])
    return time.process_time() - start


def compare(ref_points, ref_cis, tdes, ci_tol):
    """Largest point and CI deviations between the reference and a tdes stats JSON."""
    point_dev, ci_dev = 0.0, 0.0
    for t, ms in ref_points["per_task"].items():
        for m, s in ms.items():
            for k, v in s.items():
                w = tdes["per_task"][t][m][k]
                if v is None or w is None:
                    if v is not w:
                        raise SystemExit(f"per_task {t} {m} {k}: {v} vs {w}")
                    continue
                point_dev = max(point_dev, abs(v - w))
    for m, a in ref_points["aggregate"].items():
        for k, v in a.items():
            point_dev = max(point_dev, abs(v - tdes["aggregate"][m][k]))
        for k, (lo, hi) in ref_cis["aggregate"][m].items():
            tlo, thi = tdes["aggregate"][m][k]
            ci_dev = max(ci_dev, abs(lo - tlo), abs(hi - thi))
        prof = tdes["performance_profile"][m]
        point_dev = max(point_dev, float(np.max(np.abs(
            np.array(ref_points["performance_profile"][m]["fraction"]) - prof["fraction"]))))
    tpoi = {(p["x"], p["y"]): p for p in tdes["probability_of_improvement"]}
    for p, c in zip(ref_points["probability_of_improvement"], ref_cis["probability_of_improvement"]):
        q = tpoi[(p["x"], p["y"])]
        point_dev = max(point_dev, abs(p["p"] - q["p"]))
        ci_dev = max(ci_dev, abs(c["ci"][0] - q["ci"][0]), abs(c["ci"][1] - q["ci"][1]))
    print(f"compare: max point deviation {point_dev:.3g}, max CI deviation {ci_dev:.3g} "
          f"(tolerance {ci_tol})")
    return point_dev < 1e-12 and ci_dev <= ci_tol


def main():
    ap = argparse.ArgumentParser(description=__doc__,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    src = ap.add_mutually_exclusive_group(required=True)
    src.add_argument("--results", help="results CSV (task,method,seed,success_rate)")
    src.add_argument("--synthetic", help="TASKSxMETHODSxSEEDS benchmark table, e.g. 3x4x9")
    ap.add_argument("--baseline", default="")
    ap.add_argument("--reps", type=int, default=50000)
    ap.add_argument("--profile-reps", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--confidence", type=float, default=0.95)
    ap.add_argument("--compare", help="tdes stats JSON to check against the reference")
    ap.add_argument("--ci-tol", type=float, default=0.02,
                    help="allowed CI difference (Monte Carlo error), default 0.02")
    ap.add_argument("--tdes-eval", help="tdes-eval binary: run and time it on the same table")
    ap.add_argument("--rliable-reps", type=int, default=0,
                    help="time this many reps of rliable's per-rep style and extrapolate")
    ap.add_argument("--json", help="write the reference numbers here")
    args = ap.parse_args()

    if args.results:
        data = load_results(args.results)
    else:
        t, m, s = (int(v) for v in args.synthetic.split("x"))
        data = synthetic(t, m, s)
    shape = (f"{len(data)} tasks x {len(next(iter(data.values())))} methods x "
             f"{len(next(iter(next(iter(data.values())).values())))} seeds")
    taus = np.linspace(0.0, 1.0, 101)

    points = point_estimates(data, args.baseline, taus)
    start, cpu_start = time.perf_counter(), time.process_time()
    cis = bootstrap(data, args.baseline, args.reps, args.profile_reps, args.seed,
                    args.confidence, taus)
    numpy_seconds = time.perf_counter() - start
    numpy_cpu = time.process_time() - cpu_start
    print(f"numpy reference: {shape}, {args.reps} reps + {args.profile_reps} profile reps: "
          f"{numpy_seconds:.3f} s wall, {numpy_cpu:.3f} s CPU")
    if args.rliable_reps > 0:
        sec = rliable_style_seconds(data, args.baseline, args.rliable_reps, args.seed)
        print(f"rliable-style loop: {args.rliable_reps} reps in {sec:.3f} s CPU, "
              f"{sec / args.rliable_reps * args.reps:.1f} s extrapolated to {args.reps} reps")
    if args.json:
        with open(args.json, "w") as f:
            json.dump({"points": points, "cis": cis, "seconds": numpy_seconds}, f, indent=1)

    ok = True
    tdes = None
    if args.tdes_eval:
        with tempfile.TemporaryDirectory() as tmp:
            csv_path = os.path.join(tmp, "results.csv")
            out = os.path.join(tmp, "stats.json")
            write_csv(data, csv_path)
            cmd = [args.tdes_eval, "--log-level", "warn", "stats", "--results", csv_path,
                   "--reps", str(args.reps), "--profile-reps", str(args.profile_reps),
                   "--seed", str(args.seed), "--confidence", str(args.confidence),
                   "--json", out]
            if args.baseline:
                cmd += ["--baseline", args.baseline]
            start = time.perf_counter()
            before = resource.getrusage(resource.RUSAGE_CHILDREN)
            subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
            sec = time.perf_counter() - start
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpu = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
            print(f"tdes-eval stats (whole process): {sec:.3f} s wall, {cpu:.3f} s CPU; "
                  f"{numpy_seconds / sec:.1f}x (wall), {numpy_cpu / cpu:.1f}x (CPU) faster than "
                  "the numpy reference")
            with open(out) as f:
                tdes = json.load(f)
    elif args.compare:
        with open(args.compare) as f:
            tdes = json.load(f)
    if tdes is not None:
        ok = compare(points, cis, tdes, args.ci_tol)
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
