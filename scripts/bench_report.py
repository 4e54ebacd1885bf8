#!/usr/bin/env python3
"""Turns env_benchmark's JSON into the docs/benchmarks.md table.

Usage: build/benchmarks/env_benchmark --benchmark_format=json > env.json
       /usr/bin/python3 scripts/bench_report.py env.json
Prints, per task and env count: env steps/s at 1 and 2 threads, the raw mj_step limit of the same
scene in env-step equivalents, the task's overhead on top of physics, and the 2-thread speedup.
"""
import json
import re
import sys


def main(path):
    data = json.load(open(path))
    rate = {}
    for b in data["benchmarks"]:
        m = re.match(r"(EnvStep|Physics)/(\w+)/envs:(\d+)/threads:(\d+)", b["name"])
        if not m:
            continue
        kind, task, envs, threads = m.group(1), m.group(2), int(m.group(3)), int(m.group(4))
        rate[(kind, task, envs, threads)] = b["items_per_second"]
    tasks = sorted({k[1] for k in rate}, key=lambda t: list(k[1] for k in rate).index(t))
    print("| task | envs | env steps/s, 1 thr | physics limit, 1 thr | task overhead, 1 thr | "
          "env steps/s, 2 thr | physics limit, 2 thr | task overhead, 2 thr | 2-thread speedup |")
    print("|---|---|---|---|---|---|---|---|---|")
    for task in tasks:
        for envs in sorted({k[2] for k in rate if k[1] == task}):
            row = [task, str(envs)]
            for threads in (1, 2):
                env = rate.get(("EnvStep", task, envs, threads))
                phys = rate.get(("Physics", task, envs, threads))
                row += [f"{env:,.0f}", f"{phys:,.0f}", f"{100 * (phys / env - 1):.1f}%"]
            speedup = rate[("EnvStep", task, envs, 2)] / rate[("EnvStep", task, envs, 1)]
            row.append(f"{speedup:.2f}x")
            print("| " + " | ".join(row) + " |")


if __name__ == "__main__":
    main(sys.argv[1])
