"""raylab.render: analytic values, bit-for-bit agreement with `raylab render`, the keywords' validation,
the array's layout, Ctrl-C and the GIL."""
import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import numpy as np
import pytest

import raylab
from conftest import read_json, read_pfm


def furnace_mean(**options):
    """Mean pixel value of a furnace render and the half-width of its 5-sigma interval: pixels are independent
    estimates (their own random sequences), so the mean's standard error is the pixels' deviation / sqrt(N)."""
    image, stats = raylab.render("furnace:0.5", size=(32, 32), seed=3, **options)
    values = image.mean(axis=2).ravel()
    return values.mean(), 5 * values.std(ddof=1) / np.sqrt(values.size), stats


@pytest.mark.parametrize("algo", ["pt", "bpt"])
def test_white_furnace_gives_the_analytic_value(algo):
    # Albedo a = 1/2, L_e = 1: L = L_e / (1 - a) = 2 (paths long enough for a^k to vanish in float).
    mean, tol, stats = furnace_mean(algo=algo, spp=16)
    assert stats["iterations"] == 16 and stats["algo"] == algo
    assert tol > 0  # Russian roulette makes the estimate noisy, so the interval is the variance's
    assert abs(mean - 2.0) < tol + 1e-6, (mean, tol)


def test_max_depth_truncates_the_furnace_series():
    # At most 3 segments: emission after 1, 2 and 3 segments, 1 + a + a^2 = 1.75 (not 2: the keyword counts).
    mean, tol, stats = furnace_mean(spp=16, max_depth=3)
    assert stats["max_depth"] == 3
    assert abs(mean - 1.75) < tol + 1e-6, (mean, tol)


CLI_CASES = {
    "pt": dict(algo="pt", spp=2, seed=7),
    "vcm": dict(algo="vcm", spp=2, seed=1, radius=0.01, max_depth=5),
    "mapping": dict(mapping="regeneration-mk", kernels=2, spp=2),
}


def cli_args(options):
    args = []
    for key, value in options.items():
        args += ["--" + key.replace("_", "-"), value]
    return args


def assert_same_image(image, expected):
    """Bit for bit in a strict-FP build. In the default build (-ffp-contract=fast) the module and the CLI are
    two link units, and the linker may keep another inline copy of a kernel function (bsdf.h, ...) in each,
    fused differently: then the same paths give the last bits of a few pixels differently (seen: rl::sampleBsdf,
    0.3 % of the pixels, 1 ulp). Another seed or option would change every pixel, far beyond the tolerance."""
    assert image.shape == expected.shape and image.dtype == expected.dtype
    if raylab.build_info()["strict_fp"]:
        assert np.array_equal(image, expected), np.abs(image - expected).max()
    else:
        assert (image == expected).mean() > 0.95
        np.testing.assert_allclose(image, expected, rtol=1e-5, atol=1e-7)


@pytest.mark.parametrize("case", CLI_CASES)
def test_image_and_counts_equal_the_cli(case, cli, tmp_path):
    options = CLI_CASES[case]
    image, stats = raylab.render("smallvcm:1", size=(40, 30), **options)
    out, js = tmp_path / "cli.pfm", tmp_path / "cli.json"
    cli("render", "smallvcm:1", "--size", "40x30", *cli_args(options), "-o", out, "--stats", js, "--quiet")
    assert_same_image(image, read_pfm(out))  # the file parsed here, not by raylab: the orientation too
    j = read_json(js)
    assert (stats["iterations"], stats["closest_hit_rays"], stats["shadow_rays"]) == (
        j["iterations"], j["closest_hit_rays"], j["shadow_rays"])  # the same paths
    assert stats["algo"] == j["algo"] and stats["max_depth"] == j["max_depth"]


def test_array_shape_dtype_and_orientation(tmp_path):
    # An emitting quad above a black one, facing the default camera (which looks along -z at the +z side).
    (tmp_path / "m.mtl").write_text("newmtl light\nKd 0 0 0\nKe 4 4 4\nnewmtl black\nKd 0 0 0\n")
    (tmp_path / "s.obj").write_text(
        "mtllib m.mtl\n"
        "v -1 0.1 0\nv 1 0.1 0\nv 1 1 0\nv -1 1 0\n"
        "v -1 -1 0\nv 1 -1 0\nv 1 -0.1 0\nv -1 -0.1 0\n"
        "usemtl light\nf 1 2 3\nf 1 3 4\nusemtl black\nf 5 6 7\nf 5 7 8\n")
    image, stats = raylab.render(tmp_path / "s.obj", size=(48, 32), spp=1)
    assert image.shape == (32, 48, 3) and image.dtype == np.float32 and image.flags.c_contiguous
    assert (stats["width"], stats["height"]) == (48, 32)
    rows = image.mean(axis=(1, 2))
    assert rows[:12].min() > 1 and rows[-12:].max() == 0, rows  # row 0 is the top row


def test_stats_keys():
    _, stats = raylab.render("furnace:0.5", size=(8, 8), spp=2)
    for key in ("iterations", "seconds", "prepare_seconds", "closest_hit_rays", "shadow_rays", "rays_per_second",
                "device", "device_description", "nan_inf_dropped", "interrupted"):
        assert key in stats, key
    assert stats["device"].startswith("cpu") and stats["interrupted"] is False
    assert "rmse_curve" not in stats
    _, one = raylab.render("furnace:0.5", size=(8, 8), spp=1, threads=1)
    assert one["device_description"] == "cpu: 1 threads"  # the keyword reaches the driver


def test_reference_gives_the_rmse_curve(tmp_path):
    reference, _ = raylab.render("furnace:0.5", size=(16, 16), spp=4)
    _, stats = raylab.render("furnace:0.5", size=(16, 16), time=0.3, reference=reference)
    curve = stats["rmse_curve"]
    assert curve and all(p["rmse"] >= 0 and p["iterations"] >= 1 for p in curve)
    path = tmp_path / "ref.exr"
    raylab.save_image(reference, path)
    _, from_file = raylab.render("furnace:0.5", size=(16, 16), spp=2, reference=path)
    assert from_file["rmse_curve"]
    with pytest.raises(ValueError, match="reference is 16x16, the render 8x8"):
        raylab.render("furnace:0.5", size=(8, 8), spp=1, reference=reference)


@pytest.mark.parametrize("options, message", [
    (dict(spp=0), "--spp"),
    (dict(spp=1.5), "--spp"),
    (dict(spp=True), "spp"),
    (dict(time=-1), "--time"),
    (dict(spp=4, time=1.0), "either --spp or --time"),
    (dict(algo="nope"), "--algo"),
    (dict(device="gpu"), "--device"),
    (dict(mapping="vcm-mk", algo="pt"), "mapping 'vcm-mk' maps --algo vcm, not --algo pt"),
    (dict(kernels=9, mapping="regeneration-mk"), "--kernels"),
    (dict(radius=0.01), "--radius"),
    (dict(clusters=4), "--clusters"),
    (dict(max_depth=0), "--max-depth"),
    (dict(size=(0, 8)), "--size"),
    (dict(size="8by8"), "--size"),
    (dict(threads=-1), "--threads"),
    (dict(fov=200), "--fov"),
    (dict(frobnicate=1), "unknown keyword 'frobnicate'"),
    (dict(output="x.exr"), "unknown keyword 'output'"),  # the image is returned, not written
])
def test_bad_keywords_and_values_raise_value_error(options, message):
    with pytest.raises(ValueError, match=message):
        raylab.render("furnace:0.5", **options)


def test_missing_and_bad_scenes(tmp_path):
    with pytest.raises(FileNotFoundError):
        raylab.render(tmp_path / "missing.obj", spp=1)
    with pytest.raises(FileNotFoundError):
        raylab.render("furnace:0.5", spp=1, reference=tmp_path / "missing.exr")
    bad = tmp_path / "scene.xyz"
    bad.write_text("not a scene")
    with pytest.raises(raylab.SceneError, match="unknown scene format"):
        raylab.render(bad, spp=1)
    with pytest.raises(raylab.SceneError):
        raylab.render("smallvcm:9", spp=1)


def test_gil_is_released_while_rendering():
    done = threading.Event()
    worker = threading.Thread(target=lambda: (raylab.render("furnace:0.5", size=(32, 32), time=0.5), done.set()))
    worker.start()
    ticks = 0
    while not done.is_set() and worker.is_alive():
        ticks += 1
        time.sleep(0.001)
    worker.join()
    assert done.is_set()
    assert ticks > 50  # ~500 with the GIL free; about none if the render held it


def test_ctrl_c_stops_the_render():
    script = textwrap.dedent("""
        import sys, raylab
        print("rendering", flush=True)
        raylab.render("smallvcm:1", size=(64, 64), time=60)
        print("finished", flush=True)
    """)
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env=dict(os.environ))
    assert p.stdout.readline().strip() == "rendering"
    time.sleep(1.0)
    start = time.monotonic()
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=30)
    assert "KeyboardInterrupt" in err, err
    assert "finished" not in out and p.returncode != 0
    assert time.monotonic() - start < 10


def test_cuda_without_a_gpu_raises_device_unavailable():
    try:
        image, stats = raylab.render("furnace:0.5", size=(8, 8), spp=1, device="cuda")
    except raylab.DeviceUnavailable as e:  # a build without CUDA, or no usable GPU: the engine's message
        assert str(e)
    else:
        assert raylab.build_info()["cuda"] and stats["device"].startswith("cuda") and image.shape == (8, 8, 3)
