#!/usr/bin/env python3
"""Render a built-in scene from Python, print its statistics, save a PNG (docs/python.md).

    PYTHONPATH=build/python /usr/bin/python3 examples/python_render.py [out.png] [--spp N] [--size WxH]

Every keyword of raylab.render is an option of `raylab render` (raylab.render_options() lists them).
"""
import argparse

import numpy as np

import raylab

parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
parser.add_argument("png", nargs="?", default="python_render.png")
parser.add_argument("--spp", type=int, default=16)
parser.add_argument("--size", default="256x256")
args = parser.parse_args()
width, height = map(int, args.size.split("x"))

# What is in the scene, then a render: a wide-SIMD mapping of VCM on the CPU.
scene = raylab.load("smallvcm:1", size=(width, height))
print(f"{scene.spec}: {scene.triangles} triangles, {scene.lights} lights, {scene.materials} materials")
image, stats = raylab.render("smallvcm:1", mapping="vcm-mk", spp=args.spp, size=(width, height), seed=1)
print(f"{stats['algo']} on {stats['device_description']}: {stats['iterations']} iterations in {stats['seconds']:.2f} s, "
      f"{stats['rays_per_second'] / 1e6:.2f} Mrays/s, {stats['nan_inf_dropped']} NaN/Inf dropped")

# The image is an H x W x 3 float32 array of linear radiance, row 0 the top row.
print(f"image {image.shape}, mean radiance {image.mean():.4f}, brightest pixel {image.max():.3f}")
assert np.isfinite(image).all()
raylab.save_image(image, args.png, exposure=0.5)
print(f"wrote {args.png}")
