"""raylab.save_image / raylab.load_image: raylab's image I/O from NumPy."""
import numpy as np
import pytest

import raylab
from conftest import read_pfm


def gradient(h=6, w=5):
    y, x = np.mgrid[0:h, 0:w].astype(np.float32)
    return np.stack([x / w, y / h, np.full_like(x, 0.25)], axis=2)


@pytest.mark.parametrize("ext", ["exr", "pfm"])
def test_float_formats_round_trip_exactly(ext, tmp_path):
    a = gradient() * np.float32(3.7)
    path = tmp_path / f"a.{ext}"
    raylab.save_image(a, path)
    b = raylab.load_image(path)
    assert b.dtype == np.float32 and b.shape == a.shape
    assert np.array_equal(a, b)


def test_row_zero_is_the_top_row(tmp_path):
    a = gradient()
    raylab.save_image(a, tmp_path / "a.pfm")
    assert np.array_equal(read_pfm(tmp_path / "a.pfm"), a)  # independent reader: the file's last row is a[0]


def test_png_is_8_bit_srgb(tmp_path):
    a = gradient()
    raylab.save_image(a, tmp_path / "a.png")
    assert (tmp_path / "a.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    b = raylab.load_image(tmp_path / "a.png")
    assert b.shape == a.shape and np.abs(b - a).max() < 0.01  # 8-bit sRGB steps
    raylab.save_image(a, tmp_path / "b.png", exposure=1.0)
    assert raylab.load_image(tmp_path / "b.png")[0, 1, 0] > b[0, 1, 0]


def test_conversions_and_errors(tmp_path):
    raylab.save_image(gradient().astype(np.float64), tmp_path / "d.exr")  # converted to float32
    assert raylab.load_image(tmp_path / "d.exr").dtype == np.float32
    with pytest.raises(ValueError, match="shape"):
        raylab.save_image(np.zeros((4, 4)), tmp_path / "x.exr")
    with pytest.raises(ValueError, match="exposure"):
        raylab.save_image(gradient(), tmp_path / "x.png", exposure=float("nan"))
    with pytest.raises(FileNotFoundError):
        raylab.load_image(tmp_path / "missing.exr")
    (tmp_path / "bad.pfm").write_bytes(b"PF\n2 2\n-1\n")
    with pytest.raises(raylab.ImageError, match="bad.pfm"):
        raylab.load_image(tmp_path / "bad.pfm")
