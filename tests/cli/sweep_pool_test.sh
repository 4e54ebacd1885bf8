#!/usr/bin/env bash
# scripts/sweep's worker pool: the smallest key runs first, and a job queued to run after others
# (a piece's record, after its arms) holds no worker while it waits, so a later piece's
# pretraining starts beside the last arm of the one before. Usage: sweep_pool_test.sh <build_dir> <source_dir>
set -euo pipefail
src=$2
/usr/bin/python3 - "$src/scripts/sweep" <<'PY'
import importlib.machinery, importlib.util, sys, threading

loader = importlib.machinery.SourceFileLoader("sweep", sys.argv[1])
spec = importlib.util.spec_from_loader("sweep", loader)
sweep = importlib.util.module_from_spec(spec)
loader.exec_module(sweep)

pool = sweep.SeedFirstPool(2)
try:
    release, later_started = threading.Event(), threading.Event()
    order = []
    # piece 0's last arm runs until released; its record waits for it
    arm = pool.submit((0, 1), lambda: (release.wait(30), order.append("arm")))
    record = pool.submit_after([arm], (0, 2), lambda: order.append("record"))
    # piece 1's pretraining takes the second worker at once, not after the arm
    later = pool.submit((1, 0), lambda: (later_started.set(), order.append("pretrain 1")))
    assert later_started.wait(10), "a job waiting on others held the second worker"
    later.result(10)
    assert not record.done(), "the record ran before the arm it waits for"
    release.set()
    record.result(10)
    assert order == ["pretrain 1", "arm", "record"], order
    # a failed dependency reaches the waiting job, which raises when it reads it
    failed = pool.submit((2, 1), lambda: 1 / 0)
    reader = pool.submit_after([failed], (2, 2), lambda: failed.result())
    try:
        reader.result(10)
        raise AssertionError("the failure of a dependency was lost")
    except ZeroDivisionError:
        pass
    # no dependency: queued at once
    assert pool.submit_after([], (3, 0), lambda: 7).result(10) == 7
finally:
    pool.shutdown()
# one worker, busy while the jobs queue: the smallest key first, equal keys first in first out
pool = sweep.SeedFirstPool(1)
try:
    gate, ran = threading.Event(), []
    pool.submit((0, 0), gate.wait, 30)
    jobs = [pool.submit(k, ran.append, name) for k, name in
            [((5, 0), "c"), ((4, 1), "b1"), ((4, 1), "b2"), ((4, 0), "a")]]
    gate.set()
    for j in jobs:
        j.result(10)
    assert ran == ["a", "b1", "b2", "c"], ran
finally:
    pool.shutdown()
print("sweep_pool_test: ok")
PY
