"""raylab.catalog / algorithms / mappings: the one catalog, as `raylab list` prints it; the keyword lists
come from the CLI's option definitions and are documented."""
import pytest

import raylab
from conftest import SOURCE_DIR


def test_catalog_is_the_cli_list(cli):
    listing = cli("list")
    assert listing.startswith(raylab.format_catalog())
    c = raylab.catalog()
    assert raylab.algorithms() == [a["name"] for a in c["algorithms"]]
    assert raylab.mappings() == [m["name"] for m in c["mappings"]]
    for name in raylab.algorithms() + raylab.mappings():
        assert f"  {name} " in listing, name
    assert {"pt", "bpt", "vcm"} <= set(raylab.algorithms())
    by_name = {a["name"]: a for a in c["algorithms"]}
    for m in c["mappings"]:
        assert m["name"] in by_name[m["algorithm"]]["mappings"]
    assert "cpu" in [d["name"] for d in c["devices"]]
    assert any(s["name"].startswith("furnace") for s in c["builtin_scenes"])


def test_every_catalog_algorithm_renders():
    for a in raylab.catalog()["algorithms"]:
        if "cpu" in a["devices"]:
            image, stats = raylab.render("furnace:0.5", algo=a["name"], size=(4, 4), spp=1)
            assert image.shape == (4, 4, 3) and stats["algo"] == a["name"]


def test_keywords_are_the_cli_options():
    render = {o["keyword"]: o for o in raylab.render_options()}
    assert render["max_depth"]["option"] == "--max-depth"
    assert {"algo", "spp", "time", "size", "seed", "mapping", "device", "radius", "reference", "clusters"} <= set(render)
    assert not {"output", "png", "stats", "log", "quiet", "help"} & set(render)
    rte = {o["keyword"] for o in raylab.rte_options()}
    assert {"workload", "accel", "config", "treelets", "memory_latency", "size"} <= rte
    assert not {"json", "output"} & rte


@pytest.mark.parametrize("options", [raylab.render_options, raylab.rte_options])
def test_docs_list_every_keyword(options):
    doc = (SOURCE_DIR / "docs" / "python.md").read_text()
    missing = [o["keyword"] for o in options() if f"`{o['keyword']}`" not in doc]
    assert not missing, f"docs/python.md lacks {missing} (regenerate its keyword tables)"
