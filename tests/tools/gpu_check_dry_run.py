#!/usr/bin/env python3
"""ctest GpuCheck.DryRun: scripts/gpu-bundle and scripts/gpu-check with the CPU back end standing in for the
GPU, so that a broken script, bundle or $OUT layout is caught before a GPU is lent.

    gpu_check_dry_run.py SOURCE_DIR BUILD_DIR WORK_DIR

1. a development bundle of BUILD_DIR/raylab (scripts/gpu-bundle --from-build): its ldd check must pass;
2. scripts/gpu-check --dry-run --quick: exit 0, every row PASS or WARN, the $OUT layout the device tool
   returns (at most 8 files, plain names, no sub-folders), a table row per plan row with finite numbers;
3. the same with the stand-in GPU rendering another seed (--fault-seed-offset): its rows must FAIL (exit 1).
"""
import json
import math
import os
import re
import shutil
import subprocess
import sys

src, build, work = sys.argv[1:4]
shutil.rmtree(work, ignore_errors=True)
os.makedirs(work)
bundle, out, bad = (os.path.join(work, d) for d in ("bundle", "out", "out-fault"))


def run(args, expect):
    p = subprocess.run(args, capture_output=True, text=True, timeout=600)
    sys.stdout.write(p.stdout[-4000:] + p.stderr[-4000:])
    assert p.returncode == expect, "%s exited with %d, expected %d" % (args[0], p.returncode, expect)
    return p.stdout


run([os.path.join(src, "scripts", "gpu-bundle"), "--from-build", build, "--out", bundle], 0)
for f in ("bin/raylab", "manifest.json", "scenes/cornell-box-mcguire/CornellBox-Glossy.obj",
          "scenes/glossy/cornell-glossy.xml", "scenes/bitterli-cornell-box/scene.xml"):
    assert os.path.isfile(os.path.join(bundle, f)), "bundle lacks " + f
assert "../cornell-box-mcguire/" in open(os.path.join(bundle, "scenes/glossy/cornell-glossy.xml")).read()

check = [os.path.join(src, "scripts", "gpu-check"), "--dry-run", "--quick", "--bundle", bundle]
plan = run(check + ["--plan"], 0)
planned = int(re.search(r"^(\d+) rows, estimated", plan, re.M).group(1))
run(check + ["--out", out], 0)
files = sorted(os.listdir(out))
assert len(files) <= 8, files
for f in files:
    assert re.fullmatch(r"[A-Za-z0-9._-]+", f) and os.path.isfile(os.path.join(out, f)), f
for f in ("table.txt", "results.json", "log.txt"):
    assert f in files, f
assert sum(f.endswith(".png") for f in files) == 4, files
res = json.load(open(os.path.join(out, "results.json")))
rows = res["rows"]
assert len(rows) == planned and res["dry_run"], (len(rows), planned)
for r in rows:
    assert r["verdict"] in ("PASS", "WARN"), r
    for k in ("divergence_rate", "ratio", "min_p", "ms_per_frame", "mrays_per_s"):
        if r.get(k) is not None:
            assert math.isfinite(r[k]), (k, r)
    if r["test"] == "same-paths":
        assert r["divergence_rate"] == 0.0, r  # the CPU against itself with the same seed
table = open(os.path.join(out, "table.txt")).read()
assert sum(1 for line in table.splitlines() if re.search(r" (PASS|WARN|FAIL|SKIP) ", line)) == planned, table

run(check + ["--out", bad, "--rows", "cornell-glossy/(pt|streaming-bpt)$", "--fault-seed-offset", "1"], 1)
bad_rows = json.load(open(os.path.join(bad, "results.json")))["rows"]
assert len(bad_rows) == 2 and all(r["verdict"] == "FAIL" for r in bad_rows), bad_rows
print("gpu-check dry run: %d rows PASS/WARN, %d files in $OUT, a wrong image FAILs" % (planned, len(files)))
