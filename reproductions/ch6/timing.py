"""Measure what one chapter 6 job costs on this machine, to size a profile.

    python -m reproductions.ch6.timing quick                       # one job per (experiment, method, data set), first seed
    python -m reproductions.ch6.timing quick --only ll_nl/dda_nl   # one experiment/method (repeatable; prefix match)
    python -m reproductions.ch6.timing full --only ll_nl/dda_nl/cifar10-3v2   # one full-size job (10,000/2,000 images)

Each job runs in this process exactly as the harness runs it (``harness.runner.run_job``) into a
throw-away results folder (``--results``, default a temporary one) with one torch thread, and
its wall time is printed; the chapter's ``estimated_seconds`` come from these numbers.
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("profile", choices=["smoke", "quick", "full"])
    ap.add_argument("--only", action="append", default=[], help="experiment/method[/env] (repeatable)")
    ap.add_argument("--results", default=None)
    ap.add_argument("--data-dir", default=os.environ.get("AZIZ_DATA_DIR"))
    args = ap.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    from harness.config import load_chapter, resolve_jobs
    from harness.records import Record
    from harness.runner import run_job

    cfg = load_chapter("ch6")
    root = Path(args.results or tempfile.mkdtemp(prefix="ch6-timing-"))
    picked = []
    for exp in cfg["experiments"]:
        for job in resolve_jobs(cfg, exp, args.profile):
            if job.seed != min(j.seed for j in resolve_jobs(cfg, exp, args.profile)):
                continue
            key = f"{exp}/{job.algorithm}/{job.env}"
            if args.only and not any(key.startswith(o) for o in args.only):
                continue
            picked.append(job)
    print(f"{len(picked)} jobs, records under {root}", flush=True)
    for job in picked:
        t = time.perf_counter()
        res = run_job(job, root, args.data_dir)
        wall = time.perf_counter() - t
        m = (Record(job.record_dir(root)).summary() or {}).get("metrics") or {}
        print(f"{job.experiment:<12} {job.algorithm:<15} {job.env:<12} {res['status']:<7} {wall:7.1f} s"
              f"  learners {m.get('n_learners')}  val err {m.get('misclassified_val')}/{m.get('n_val')}"
              + (f"  {res.get('error')}" if res["status"] == "failed" else ""), flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
