#!/usr/bin/env python3
"""Writes the small seed corpora of the fuzz targets into tests/fuzz/corpus/{pcd,ply,config}.

Every seed is a valid file the reader accepts (so the fuzzer starts from deep inside the parsers):
PCD ascii / binary / binary_compressed (LZF literal runs) with x y z intensity t plane_id, a
padding field and a COUNT > 1 field; PLY ascii / binary little and big endian with a face element
(list property) before and after the vertices; configs from configs/default.yaml and small variants.
Deterministic: re-running writes the same bytes. Usage: python3 tests/fuzz/make_corpus.py
"""
import os
import struct

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
OUT = os.path.join(HERE, "corpus")

POINTS = [(1.0 + 0.5 * i, -2.0 + 0.25 * i, 0.5 * (i % 3), 10.0 * i, 0.001 * i, i % 2) for i in range(6)]


def write(kind, name, data):
    os.makedirs(os.path.join(OUT, kind), exist_ok=True)
    with open(os.path.join(OUT, kind, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def lzf_literal(raw):
    """LZF stream of literal runs only (control byte c < 32: c + 1 literal bytes follow)."""
    out = bytearray()
    for i in range(0, len(raw), 32):
        chunk = raw[i:i + 32]
        out.append(len(chunk) - 1)
        out += chunk
    return bytes(out)


def pcd_header(fields, sizes, types, counts, n, data):
    return ("# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n"
            f"FIELDS {' '.join(fields)}\nSIZE {' '.join(map(str, sizes))}\nTYPE {' '.join(types)}\n"
            f"COUNT {' '.join(map(str, counts))}\nWIDTH {n}\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\n"
            f"POINTS {n}\nDATA {data}\n")


def pcd_seeds():
    fields = ["x", "y", "z", "intensity", "t", "plane_id"]
    sizes, types, counts = [4, 4, 4, 4, 8, 4], ["F", "F", "F", "F", "F", "I"], [1] * 6
    fmt = "<ffffdi"
    n = len(POINTS)
    ascii_body = "".join(f"{x} {y} {z} {i} {t} {l}\n" for x, y, z, i, t, l in POINTS)
    write("pcd", "ascii.pcd", pcd_header(fields, sizes, types, counts, n, "ascii") + ascii_body)
    binary = b"".join(struct.pack(fmt, *p) for p in POINTS)
    write("pcd", "binary.pcd", pcd_header(fields, sizes, types, counts, n, "binary").encode() + binary)
    # binary_compressed: the columns one after another (structure of arrays), then LZF.
    columns = b"".join(struct.pack("<" + fmt[1 + k] * n, *[p[k] for p in POINTS]) for k in range(len(fields)))
    comp = lzf_literal(columns)
    write("pcd", "binary_compressed.pcd",
          pcd_header(fields, sizes, types, counts, n, "binary_compressed").encode() +
          struct.pack("<II", len(comp), len(columns)) + comp)
    # x y z only, uint8 intensity, a padding field and a COUNT 3 field (skipped values).
    f2, s2, t2, c2 = ["x", "y", "z", "_", "normal", "intensity"], [4, 4, 4, 1, 4, 1], ["F", "F", "F", "U", "F", "U"], [1, 1, 1, 2, 3, 1]
    body2 = b"".join(struct.pack("<fffBBfffB", x, y, z, 0, 0, 0.0, 0.0, 1.0, int(i) % 256) for x, y, z, i, _, _ in POINTS)
    write("pcd", "padding_count.pcd", pcd_header(f2, s2, t2, c2, n, "binary").encode() + body2)
    write("pcd", "empty.pcd", pcd_header(["x", "y", "z"], [4, 4, 4], ["F", "F", "F"], [1, 1, 1], 0, "ascii"))


def ply_header(fmt, n, faces_first):
    face = "element face 1\nproperty list uchar int vertex_indices\n"
    vertex = ("element vertex %d\nproperty float x\nproperty float y\nproperty float z\n"
              "property float intensity\nproperty double t\nproperty int plane_id\n" % n)
    return ("ply\nformat %s 1.0\ncomment rigcal fuzz seed\n" % fmt + (face + vertex if faces_first else vertex + face) +
            "end_header\n")


def ply_seeds():
    n = len(POINTS)
    body = "".join(f"{x} {y} {z} {i} {t} {l}\n" for x, y, z, i, t, l in POINTS)
    write("ply", "ascii.ply", ply_header("ascii", n, False) + body + "3 0 1 2\n")
    write("ply", "ascii_face_first.ply", ply_header("ascii", n, True) + "3 0 1 2\n" + body)
    for endian, tag in (("<", "binary_little_endian"), (">", "binary_big_endian")):
        verts = b"".join(struct.pack(endian + "ffffdi", *p) for p in POINTS)
        face = struct.pack(endian + "Biii", 3, 0, 1, 2)
        write("ply", tag + ".ply", ply_header(tag, n, True).encode() + face + verts)


def config_seeds():
    with open(os.path.join(ROOT, "configs", "default.yaml")) as f:
        write("config", "default.yaml", f.read())
    write("config", "contract.yaml",
          "data: sweep/\nbase_lidar: top\nlidars:\n  top: {}\n  left:\n"
          "    initial_extrinsic: {translation_m: [0.0, 0.6, -0.35], rpy_deg: [0.0, 0.0, 90.0]}\n"
          "  right:\n    initial_extrinsic: auto\ncapture: {mode: sweep}\n")
    write("config", "noise_capture.yaml",
          "data: ../data\nbase_lidar: a\nlidars:\n  a: {min_range_m: 0.5, max_range_m: 100}\n"
          "  b:\n    noise: {range_sigma_m: 0.03, angle_sigma_deg: 0.1}\n"
          "capture: {mode: static, time_field: offset_time, time_unit: ns, time_reference: relative,"
          " min_valid_points: 10}\nkeyframes: {angle_deg: 5, distance_m: 0.2, stop_and_go: true}\nthreads: 2\n")


if __name__ == "__main__":
    pcd_seeds()
    ply_seeds()
    config_seeds()
