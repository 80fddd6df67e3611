#!/usr/bin/env python3
"""Distributed rendering's speed (docs/distributed.md): iterations per second of `raylab render` in one
process and under `mpirun -n N` (oversubscribed beyond the cores), the share of rank 0's time spent gathering
frames, and the scaling model that follows from the measured per-iteration and per-frame costs.

    python3 bench/bench_mpi.py --binary build/raylab [--scene smallvcm:1 --size 256x256 --spp 64 --repeats 3]
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile


def run(cmd, env):
    r = subprocess.run(cmd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    if r.returncode != 0:
        sys.exit("failed: " + " ".join(cmd) + "\n" + r.stdout)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--binary", default="build/raylab")
    ap.add_argument("--mpirun", default="mpirun")
    ap.add_argument("--scene", default="smallvcm:1")
    ap.add_argument("--size", default="256x256")
    ap.add_argument("--algo", default="pt")
    ap.add_argument("--spp", type=int, default=64, help="iterations in all (>= 1)")
    ap.add_argument("--ranks", default="1,2,4", help="comma-separated rank counts (1: one process, no mpirun)")
    ap.add_argument("--threads", type=int, default=1, help="worker threads per rank (>= 1)")
    ap.add_argument("--repeats", type=int, default=3, help="runs per rank count; the median run is reported")
    ap.add_argument("--json", help="write the rows here")
    a = ap.parse_args()
    if a.spp < 1 or a.threads < 1 or a.repeats < 1:
        sys.exit("--spp, --threads and --repeats must be >= 1")
    ranks = [int(r) for r in a.ranks.split(",")]
    if any(r < 1 for r in ranks):
        sys.exit("--ranks: counts must be >= 1")
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    rows = []
    with tempfile.TemporaryDirectory() as d:
        for n in ranks:
            stats = os.path.join(d, f"stats{n}.json")
            render = [a.binary, "render", a.scene, "--algo", a.algo, "--size", a.size, "--spp", str(a.spp),
                      "--threads", str(a.threads), "-q", "-o", os.path.join(d, f"img{n}.pfm"), "--stats", stats]
            cmd = render if n == 1 else [a.mpirun, "--oversubscribe", "--bind-to", "none", "-n", str(n)] + render
            runs = []  # this machine is noisy: the median of a few runs, by rate
            for _ in range(a.repeats):
                run(cmd, env)
                runs.append(json.load(open(stats)))
            runs.sort(key=lambda r: r["iterations"] / r["seconds"])
            s = runs[len(runs) // 2]
            row = {"ranks": n, "iterations": s["iterations"], "seconds": s["seconds"],
                   "iterations_per_second": s["iterations"] / s["seconds"]}
            if n > 1:
                row.update(gather_seconds=s["rank0_gather_seconds"], wait_seconds=s["rank0_wait_seconds"],
                           render_seconds=s["rank0_render_seconds"],
                           gather_share=s["rank0_gather_seconds"] / s["seconds"])
            rows.append(row)
            print(f"{n} rank(s): {row['iterations_per_second']:8.2f} iterations/s ({s['iterations']} in "
                  f"{s['seconds']:.2f} s)" + (f", rank 0 gathering {100 * row['gather_share']:.1f} % of the time, "
                                             f"waiting {100 * row['wait_seconds'] / s['seconds']:.1f} %"
                                             if n > 1 else ""))
    one = next((r for r in rows if r["ranks"] == 1), None)
    many = [r for r in rows if r["ranks"] > 1]
    if one and many:
        t_it = one["seconds"] / one["iterations"]  # one iteration on one rank's threads
        # Rank 0's cost per frame, from a run that is not oversubscribed (there rank 0's transfers also wait
        # for the cores), else from the smallest job.
        cores = max(1, (os.cpu_count() or 1) // a.threads)
        fit = [r for r in many if r["ranks"] <= cores] or [min(many, key=lambda r: r["ranks"])]
        ref = max(fit, key=lambda r: r["ranks"])
        t_g = ref["gather_seconds"] / ref["iterations"]
        print(f"per iteration {1e3 * t_it:.2f} ms, per frame gathered on rank 0 {1e3 * t_g:.3f} ms "
              f"(from the {ref['ranks']}-rank run)")
        print("model, P ranks of one such core set each: P / (t_it + P t_g) iterations/s, at most "
              f"{1 / t_g:.0f}/s; half efficiency at P = t_it / t_g = {t_it / t_g:.0f}")
        for p in (1, 2, 4, 8, 16, 64, 256):
            print(f"  P = {p:4d}: {p / (t_it + p * t_g):10.1f} iterations/s (efficiency "
                  f"{100 * t_it / (t_it + p * t_g):.0f} %)")
    if a.json:
        with open(a.json, "w") as f:
            json.dump(rows, f, indent=2)


if __name__ == "__main__":
    main()
