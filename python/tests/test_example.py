"""examples/python_render.py runs and writes its PNG."""
import subprocess
import sys

from conftest import SOURCE_DIR


def test_example_script(tmp_path):
    png = tmp_path / "example.png"
    r = subprocess.run([sys.executable, SOURCE_DIR / "examples" / "python_render.py", png, "--spp", "2", "--size",
                        "48x48"], capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    assert "vcm on cpu" in r.stdout and f"wrote {png}" in r.stdout
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
