#!/usr/bin/env python3
"""Writes the broken-input corpus of tests/tools/test_broken_inputs.cpp: files a stranger could hand raylab
(truncated, wrong magic numbers, huge declared sizes, negative or NaN values, indices out of range, missing
referenced files, garbage, empty files, directories) and cases.json, for each the command, the expected
exit code, a text the message must contain and the line it must name (if the format has lines).

    python3 tests/data/broken/make_corpus.py      # rewrites the files beside this script

The files are committed; rerun this after changing a case. `{f}` in a command is the case's file, `{out}` an
output path that must not exist afterwards.
"""
import base64
import json
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
cases = []
TRI = "v 0 0 0\nv 1 0 0\nv 0 1 0\n"


def case(name, data, expect, line=None, cmd="render {f} --spp 1 -o {out}", exit=2, binary=False):
    path = os.path.join(HERE, name)
    if data is None:  # a directory
        os.makedirs(path, exist_ok=True)
        open(os.path.join(path, ".keep"), "w").close()
    else:
        with open(path, "wb") as f:
            f.write(data if binary else data.encode())
    cases.append({"file": name, "command": cmd, "exit": exit, "contains": expect, "line": line})


def xml(body, header='<scene version="3.0.0">\n'):
    return header + body + "</scene>\n"


# ---- OBJ / MTL
case("obj-short-vertex.obj", "v 1 2\n", "vertex with fewer than 3 coordinates", 1)
case("obj-nan-vertex.obj", TRI + "v nan 0 0\nf 1 2 3\n", "non-finite vertex coordinate", 4)
case("obj-inf-vertex.obj", TRI + "v 1e999 0 0\nf 1 2 3\n", "vertex coordinate", 4)
case("obj-index-zero.obj", TRI + "f 0 1 2\n", "face index 0", 4)
case("obj-index-range.obj", TRI + "f 1 2 9\n", "vertex index 9 out of range", 4)
case("obj-negative-range.obj", TRI + "f -1 -2 -7\n", "out of range", 4)
case("obj-malformed-index.obj", TRI + "f 1 x 3\n", "malformed face index", 4)
case("obj-huge-face.obj", "".join("v %d 0 %d\n" % (i % 7, i // 7) for i in range(5000)) +
     "f " + " ".join(str(i + 1) for i in range(5000)) + "\n", "face with more than 4096 vertices", 5001)
case("obj-nan-texcoord.obj", TRI + "vt nan 0\nf 1 2 3\n", "non-finite texture coordinate", 4)
case("obj-nan-normal.obj", TRI + "vn 0 nan 1\nf 1 2 3\n", "non-finite normal coordinate", 4)
case("obj-malformed-number.obj", "v 0 0 0\nv 1 zero 0\n", "malformed vertex coordinate", 2)
case("obj-negative-kd.mtl", "newmtl m\nKd -1 -2 -3\n", "")  # used by obj-negative-kd.obj
cases.pop()
case("obj-negative-kd.obj", "mtllib obj-negative-kd.mtl\n" + TRI + "usemtl m\nf 1 2 3\n",
     "diffuse reflectance (-1.000000, -2.000000, -3.000000) must be finite and >= 0")
case("obj-nan-kd.mtl", "newmtl m\nKd nan 0.5 0.5\n", "")
cases.pop()
case("obj-nan-kd.obj", "mtllib obj-nan-kd.mtl\n" + TRI + "usemtl m\nf 1 2 3\n", "obj-nan-kd.mtl:2: Kd: 'nan'")
case("obj-negative-ks.mtl", "newmtl m\nKd 0.2 0.2 0.2\nKs -0.5 0.1 0.1\nNs 20\n", "")
cases.pop()
case("obj-negative-ks.obj", "mtllib obj-negative-ks.mtl\n" + TRI + "usemtl m\nf 1 2 3\n", "must be finite and >= 0")
case("obj-garbage.obj", "".join(chr(c) for c in range(1, 127)) * 3 + "\nv 1 2\n", "vertex with fewer than 3")

# ---- PLY
PLY_HEAD = "ply\nformat %s 1.0\nelement vertex %d\nproperty float x\nproperty float y\nproperty float z\n"
case("ply-no-magic.ply", "plx\nformat ascii 1.0\nend_header\n", "not a PLY file", 1)
case("ply-bad-format.ply", "ply\nformat binary_middle_endian 1.0\nend_header\n", "unsupported PLY format", 2)
case("ply-no-end-header.ply", PLY_HEAD % ("ascii", 3), "truncated header")
case("ply-huge-count.ply", (PLY_HEAD % ("binary_little_endian", 100000000) + "end_header\n").encode() + b"\0" * 36,
     "declares 100000000 entries", binary=True)
case("ply-huge-count-2e31.ply", (PLY_HEAD % ("binary_little_endian", 2 ** 31) + "end_header\n").encode() + b"\0" * 36,
     "declares 2147483648 entries", binary=True)
case("ply-truncated-binary.ply", (PLY_HEAD % ("binary_little_endian", 3) + "end_header\n").encode() +
     struct.pack("<5f", 0, 0, 0, 1, 0), "declares 3 entries", binary=True)
case("ply-truncated-ascii.ply", PLY_HEAD % ("ascii", 3) + "end_header\n0 0 0\n1 0 0\n", "declares 3 entries")
case("ply-face-range.ply", PLY_HEAD % ("ascii", 3) + "element face 1\nproperty list uchar int vertex_indices\n"
     "end_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n", "references vertex 7")
case("ply-missing-xyz.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
     "end_header\n0 0\n", "vertex element lacks x, y or z")
case("ply-property-first.ply", "ply\nformat ascii 1.0\nproperty float x\nend_header\n", "property before any element", 3)
case("ply-bad-type.ply", "ply\nformat ascii 1.0\nelement vertex 1\nproperty float128 x\nend_header\n",
     "unsupported property type", 4)
case("ply-float-list-count.ply", "ply\nformat ascii 1.0\nelement face 1\nproperty list float int vertex_indices\n"
     "end_header\n", "unsupported list property types", 4)
case("ply-nan-vertex.ply", PLY_HEAD % ("ascii", 3) + "end_header\n0 0 0\nnan 0 0\n0 1 0\n", "non-finite coordinate")
case("ply-empty.ply", "", "truncated header")
case("ply-bad-keyword.ply", "ply\nformat ascii 1.0\nelemnt vertex 1\nend_header\n", "unexpected header keyword", 3)

# ---- Mitsuba XML
SHAPE = '<shape type="rectangle"><bsdf type="diffuse"/></shape>\n'
case("xml-malformed.xml", '<scene version="3.0.0">\n<shape type="sphere">\n</scene>\n', "XML error", 3)
case("xml-no-scene.xml", '<notascene version="3.0.0"/>\n', "no <scene> root element")
case("xml-empty.xml", "", "XML error")
case("xml-deep.xml", '<scene version="3.0.0">\n' + '<shape type="sphere">' * 20000 + "</shape>" * 20000 +
     "\n</scene>\n", "nested more than 100 levels deep", 2)
case("xml-missing-obj.xml", xml('<shape type="obj">\n<string name="filename" value="no-such-mesh.obj"/>\n'
                                "</shape>\n"), "cannot find", 2)
case("xml-missing-ply.xml", xml('<shape type="ply">\n<string name="filename" value="meshes/none.ply"/>\n'
                                "</shape>\n"), "cannot find", 2)
case("xml-film-zero.xml", xml('<sensor type="perspective">\n<film type="hdrfilm">\n'
                              '<integer name="width" value="0"/>\n</film>\n</sensor>\n' + SHAPE),
     "each side must be in [1, 65536]", 3)
case("xml-film-huge.xml", xml('<sensor type="perspective">\n<film type="hdrfilm">\n'
                              '<integer name="width" value="100000000"/>\n<integer name="height" value="1"/>\n'
                              "</film>\n</sensor>\n" + SHAPE), "each side must be in [1, 65536]", 3)
case("xml-film-too-many-pixels.xml", xml('<sensor type="perspective">\n<film type="hdrfilm">\n'
                                         '<integer name="width" value="60000"/>\n'
                                         '<integer name="height" value="60000"/>\n</film>\n</sensor>\n' + SHAPE),
     "pixels, more than the 67108864", 3)
case("xml-spot-cutoff.xml", xml('<emitter type="spot">\n<float name="cutoff_angle" value="-5"/>\n</emitter>\n' + SHAPE),
     "spot cutoff_angle must be in (0, 180) degrees", 2)
case("xml-max-depth.xml", xml('<integrator type="path">\n<integer name="max_depth" value="-7"/>\n</integrator>\n'
                              + SHAPE), "max_depth must be -1 (unbounded) or in [1, 1048576]", 3)
case("xml-integer-garbage.xml", xml('<integrator type="path">\n<integer name="max_depth" value="abc"/>\n'
                                    "</integrator>\n" + SHAPE), "expected an integer for 'max_depth'", 3)
case("xml-negative-rgb.xml", xml('<shape type="rectangle">\n<bsdf type="diffuse">\n'
                                 '<rgb name="reflectance" value="-1, 0.5, 0.5"/>\n</bsdf>\n</shape>\n'),
     "diffuse reflectance (-1.000000, 0.500000, 0.500000) must be finite and >= 0", 3)
case("xml-nan-rgb.xml", xml('<shape type="rectangle">\n<bsdf type="diffuse">\n'
                            '<rgb name="reflectance" value="nan, 0.5, 0.5"/>\n</bsdf>\n</shape>\n'), "", 4)
case("xml-negative-roughness.xml", xml('<shape type="rectangle">\n<bsdf type="roughconductor">\n'
                                       '<float name="alpha" value="-1"/>\n</bsdf>\n</shape>\n'),
     "must be finite and >= 0", 3)
case("xml-zero-ior.xml", xml('<shape type="sphere">\n<bsdf type="dielectric">\n'
                             '<float name="int_ior" value="0"/>\n</bsdf>\n</shape>\n'), "", 3)
case("xml-float-garbage.xml", xml('<shape type="rectangle">\n<bsdf type="roughconductor">\n'
                                  '<float name="alpha" value="0.1x"/>\n</bsdf>\n</shape>\n'), "alpha", 4)
case("xml-undefined-param.xml", xml('<shape type="rectangle">\n<bsdf type="diffuse">\n'
                                    '<float name="reflectance" value="$albedo"/>\n</bsdf>\n</shape>\n'),
     "$albedo", 4)
case("xml-missing-ref.xml", xml('<shape type="rectangle">\n<ref id="no-such-bsdf"/>\n</shape>\n'), "no-such-bsdf", 3)
case("xml-degenerate-camera.xml", xml('<sensor type="perspective">\n<transform name="to_world">\n'
                                      '<matrix value="0 0 0 0 0 0 0 0 0 0 0 0 0 0 0 1"/>\n</transform>\n'
                                      "</sensor>\n" + SHAPE), "degenerate camera to_world", 2)
case("xml-negative-radiance.xml", xml('<shape type="rectangle">\n<emitter type="area">\n'
                                      '<rgb name="radiance" value="-5"/>\n</emitter>\n</shape>\n'),
     "emission")
case("xml-huge-attribute.xml", xml('<shape type="rectangle">\n<bsdf type="diffuse">\n'
                                   '<rgb name="reflectance" value="' + "1 " * 500000 + '"/>\n</bsdf>\n</shape>\n'),
     "more characters)", 4)
case("xml-singular-transform.xml", xml('<shape type="rectangle">\n<transform name="to_world">\n'
                                       '<scale value="0"/>\n</transform>\n</shape>\n'), "transform")
case("xml-garbage.xml", "\x00\x01\x02garbage<<<>>>\xff" * 20, "XML error")

# ---- scene files that are not files
case("scene-directory.obj", None, "scene-directory.obj")
case("scene-unknown-extension.fbx", "whatever\n", "unknown scene format")

# ---- images: --reference and diff
PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
REF = "render smallvcm:1 --size 8x8 --spp 1 --reference {f} --log {out}.csv -o {out}"


def png_chunk(kind, data):
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data) & 0xffffffff)


case("image-truncated.png", PNG_MAGIC + png_chunk(b"IHDR", struct.pack(">IIBBBBB", 8, 8, 8, 2, 0, 0, 0))[:10],
     "image-truncated.png", cmd=REF, binary=True)
case("image-huge.png", PNG_MAGIC + png_chunk(b"IHDR", struct.pack(">IIBBBBB", 1 << 24, 1 << 24, 8, 2, 0, 0, 0)) +
     png_chunk(b"IEND", b""), "image-huge.png", cmd=REF, binary=True)
case("image-bad-magic.exr", b"\x76\x2f\x31\x02garbage" * 4, "image-bad-magic.exr", cmd=REF, binary=True)
case("image-not-exr.exr", b"this is not an EXR file\n", "image-not-exr.exr", cmd=REF, binary=True)
case("image-huge.pfm", b"PF\n100000 100000\n-1.0\n" + b"\0" * 48, "image-huge.pfm", cmd=REF, binary=True)
case("image-bad-header.pfm", b"PX\n8 8\n-1.0\n" + b"\0" * 768, "image-bad-header.pfm", cmd=REF, binary=True)
case("image-truncated.pfm", b"PF\n8 8\n-1.0\n" + b"\0" * 100, "image-truncated.pfm", cmd=REF, binary=True)
case("image-negative-size.pfm", b"PF\n-8 8\n-1.0\n" + b"\0" * 768, "image-negative-size.pfm", cmd=REF, binary=True)
case("image-garbage.hdr", b"#?RADIANCE\nFORMAT=32-bit_rle_rgbe\n\n-Y 99999 +X 99999\n\x02\x02", "image-garbage.hdr",
     cmd=REF, binary=True)
case("image-empty.png", b"", "image-empty.png", cmd=REF, binary=True)
case("image-directory.exr", None, "image-directory.exr", cmd=REF)
case("image-wrong-size.pfm", b"PF\n4 4\n-1.0\n" + b"\0" * 192, "is 4x4, the render 8x8", cmd=REF, exit=1,
     binary=True)
case("obj-garbage-kd.mtl", "newmtl m\nKd 0.5 abc 0.5\n", "")
cases.pop()
case("obj-garbage-kd.obj", "mtllib obj-garbage-kd.mtl\n" + TRI + "usemtl m\nf 1 2 3\n", "obj-garbage-kd.mtl:2: Kd")

# ---- pbrt-v4 (src/scene/pbrt_*): file:line:column
PBRT_TRI = 'Shape "trianglemesh" "point3 P" [ 0 0 0 1 0 0 0 1 0 ] '
case("pbrt-index-range.pbrt", "WorldBegin\n" + PBRT_TRI + '"integer indices" [ 0 1 7 ]\n',
     "indices[2] = 7 is out of range (P has 3 points)", 2)
case("pbrt-nan-vertex.pbrt", 'WorldBegin\nShape "trianglemesh" "point3 P" [ 0 0 0 1 0 nan 0 1 0 ] '
     '"integer indices" [ 0 1 2 ]\n', "'point3 P' expects numbers, got 'nan'", 2)
case("pbrt-short-rgb.pbrt", 'WorldBegin\nMaterial "diffuse" "rgb reflectance" [ 0.5 0.5 ]\n',
     "'rgb reflectance' needs 3 values, got 2", 2)
case("pbrt-unterminated-string.pbrt", 'WorldBegin\nShape "trianglemesh" "string P" "oops\n', "unterminated string", 2)
case("pbrt-missing-include.pbrt", 'WorldBegin\nInclude "pbrt-missing-include-target.pbrt"\n',
     "cannot find included file", 2)
case("pbrt-include-cycle.pbrt", 'WorldBegin\nInclude "pbrt-include-cycle.pbrt"\n', "include cycle", 2)
case("pbrt-unknown-directive.pbrt", 'Camera "perspective" "float fov" [ 45 ]\nWorldBegin\nFrobnicate 1 2 3\n',
     "unknown directive 'Frobnicate'", 3)
case("pbrt-missing-plymesh.pbrt", 'WorldBegin\nShape "plymesh" "string filename" [ "pbrt-no-such-mesh.ply" ]\n',
     "cannot find PLY file", 2)

# ---- glTF 2.0 (src/scene/gltf_*): the JSON path
def gltf_triangle(indices, count=3):
    pos = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0)
    idx = struct.pack("<3H", *indices) + b"\0\0"
    buf = pos + idx
    return json.dumps({
        "asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0}, "indices": 1}]}],
        "buffers": [{"byteLength": len(buf),
                     "uri": "data:application/octet-stream;base64," + base64.b64encode(buf).decode()}],
        "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36},
                        {"buffer": 0, "byteOffset": 36, "byteLength": 6}],
        "accessors": [{"bufferView": 0, "componentType": 5126, "count": count, "type": "VEC3",
                       "min": [0, 0, 0], "max": [1, 1, 0]},
                      {"bufferView": 1, "componentType": 5123, "count": 3, "type": "SCALAR"}]})


case("gltf-index-range.gltf", gltf_triangle((0, 1, 7)), "meshes[0].primitives[0]: index 7 out of range (3 vertices)")
case("gltf-accessor-overrun.gltf", gltf_triangle((0, 1, 2), count=300), "overrun bufferViews[0] (36 bytes)")
case("gltf-missing-bin.gltf", '{"asset":{"version":"2.0"},"buffers":[{"byteLength":36,"uri":"gltf-missing-bin.bin"}]}',
     "gltf-missing-bin.bin")
case("gltf-truncated-json.gltf", '{"asset":{"version":"2.0"', "parse error")
case("gltf-truncated.glb", b"glTF\x02\x00\x00\x00\xff\xff\xff\x7f", "its GLB header declares 2147483647 bytes",
     binary=True)

# ---- found by the fuzzers (scripts/fuzz; the inputs also under tests/data/fuzz)
case("fuzz-ply-empty-element-huge-count.ply", "ply\nformat ascii 1.0\nelement a 999999999999999999\nend_header\n",
     "no 'vertex' element")
case("fuzz-xml-shapegroup-instances-itself.xml", '<scene><shape type="shapegroup" id="g"><shape type="cube"/>'
     '<shape type="instance"><ref id="g"/></shape></shape></scene>\n', "contains an instance of itself", 1)
case("fuzz-image-hdr-huge-size-no-data.hdr", "#?RADIANCE\n\n-Y 8192 +X 8192\n", "truncated HDR data", cmd=REF)
case("image-hdr-too-large.hdr", "#?RADIANCE\n\n-Y 32768 +X 32768\n", "more than the 134217728", cmd=REF)
case("image-png-content-is-jpeg.png", b"\xff\xd8\xff\xe0\x00\x10JFIF\x00", "not a PNG file (its content is JPEG)", cmd=REF,
     binary=True)

with open(os.path.join(HERE, "cases.json"), "w") as f:
    json.dump(cases, f, indent=1)
print("%d cases" % len(cases))
