"""``local`` vs ``dask`` (LocalCluster) on the real pipeline, and the LocalCluster start time.

    python benchmarks/backends.py [--trials 20] [--workers 2] [--repeat 2]

Runs the perception campaign (``--trials`` trials, ``--workers`` workers) on each backend
``--repeat`` times, alternating, into fresh folders; prints every wall time (pool / cluster
start included), the best per backend, dask's overhead relative to local, and checks that
both gave the same non-timing columns. Targets: dask within 10 % of local; LocalCluster
start <= 2 s. Timings on a shared machine are noisy: compare the best of the runs.
"""

from __future__ import annotations

import argparse
import csv
import tempfile
import time
from pathlib import Path

from waiter_cli.campaigns.loading import load_campaign
from waiter_cli.runner.driver import run_campaign


def cluster_start(workers: int, repeat: int = 3) -> list[float]:
    """Seconds from asking for a LocalCluster to its workers being registered (distributed imported first)."""
    import distributed  # noqa: F401  (import time is not the cluster's)

    from waiter_cli.runner.backends.dask import DaskBackend

    out = []
    for _ in range(repeat):
        b = DaskBackend(workers=workers)
        t0 = time.perf_counter()
        b.start_local_cluster(workers)
        b.client.wait_for_workers(workers)
        out.append(time.perf_counter() - t0)
        b.close()
    return out


def rows(path: Path) -> list[dict]:
    with open(path) as fh:
        return [{k: v for k, v in r.items() if not k.endswith("_s")} for r in csv.DictReader(fh)]


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--trials", type=int, default=20)
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--repeat", type=int, default=2)
    args = ap.parse_args()
    starts = cluster_start(args.workers)
    print(f"LocalCluster start ({args.workers} workers): " + ", ".join(f"{s:.2f}" for s in starts)
          + f" s (best {min(starts):.2f} s; target <= 2 s)")
    resolved = load_campaign("perception", trials=args.trials)
    walls: dict[str, list[float]] = {"local": [], "dask": []}
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.repeat):
            for backend in ("local", "dask"):
                t0 = time.perf_counter()
                info = run_campaign(resolved, Path(tmp) / f"{backend}{k}", workers=args.workers, fresh=True,
                                    backend=backend)
                walls[backend].append(time.perf_counter() - t0)
                passed = sum(r["status"] == "pass" for r in info.rows)
                print(f"{backend:5s} run {k + 1}: {args.trials} perception trials, {args.workers} workers: "
                      f"{walls[backend][-1]:.1f} s ({passed} pass)")
        same = rows(Path(tmp) / "local0/perception/trials.csv") == rows(Path(tmp) / "dask0/perception/trials.csv")
    best = {b: min(w) for b, w in walls.items()}
    print(f"best: local {best['local']:.1f} s, dask {best['dask']:.1f} s -> dask "
          f"{100 * (best['dask'] / best['local'] - 1):+.1f} % (target within 10 %); "
          f"rows {'identical' if same else 'DIFFER'} (non-timing columns)")


if __name__ == "__main__":
    main()
