"""raylab.rte: the statistics of `raylab rte --json`, under its keys and with its values."""
import pytest

import raylab
from conftest import SOURCE_DIR, read_json

# Triangles only (the unit intersects no spheres): the furnace, and the Cornell box of ../shared when present.
CORNELL = SOURCE_DIR.parent / "shared" / "scenes" / "cornell-box-mcguire" / "CornellBox-Original.obj"
SCENES = ["furnace:0.5"] + ([str(CORNELL)] if CORNELL.exists() else [])

HOST_TIMES = {"sim_rays_per_host_s", "sim_cycles_per_host_s", "sim_host_seconds", "build_host_seconds",
              "validate_host_seconds"}


@pytest.mark.parametrize("scene", SCENES)
@pytest.mark.parametrize("options", [
    dict(),
    dict(workload="pt", accel="node-bvh", treelets="on", memory_latency=300),
])
def test_rte_stats_agree_with_the_cli(scene, options, cli, tmp_path):
    stats = raylab.rte(scene, size=(12, 12), **options)
    js = tmp_path / "rte.json"
    args = []
    for key, value in options.items():
        args += ["--" + key.replace("_", "-"), value]
    cli("rte", scene, "--size", "12x12", *args, "--json", js)
    expected = read_json(js)
    assert set(expected) <= set(stats)
    for key in set(expected) - HOST_TIMES:
        assert stats[key] == expected[key], key
    assert stats["valid"] is True and stats["mismatches"] == 0
    assert stats["rays"] > 0 and stats["cycles"] > 0


def test_rte_config_file(tmp_path):
    config = tmp_path / "unit.json"
    config.write_text('{"memoryLatency": 123}')
    assert raylab.rte("furnace:0.5", size=(6, 6), config=config)["config"]["memoryLatency"] == 123


@pytest.mark.parametrize("options, message", [
    (dict(memory_latency=0), "--memory-latency"),
    (dict(treelets="maybe"), "--treelets"),
    (dict(workload="ao8"), "--workload"),
    (dict(accel="kd"), "--accel"),
    (dict(json="x.json"), "unknown keyword 'json'"),
])
def test_rte_bad_options(options, message):
    with pytest.raises(ValueError, match=message):
        raylab.rte("furnace:0.5", size=(4, 4), **options)


def test_rte_refuses_spheres():
    with pytest.raises(ValueError, match="triangles only"):
        raylab.rte("smallvcm:1", size=(4, 4))
