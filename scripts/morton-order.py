#!/usr/bin/env python3
"""Writes a copy of a binary little-endian PLY triangle mesh renumbered for locality.

An experiment tool for issue #13 (preparation speed), not part of the program: it measures
what an internal renumbering would gain before the program does one. The vertices go in
Morton (Z-curve) order of their positions, quantised to 1024 steps a side of the bounding
box; the faces keep their order (`vertices`) or are sorted by their smallest new vertex id
(`both`). The shape is the same. With `vertices` each vertex's sums run over its faces in the
same order (the same bits, permuted), but rtsc's feature size samples vertices by id, so
compare drawings with `--feature-size` fixed; with `both` the sums run in another order and
their last bits change.

    python3 scripts/morton-order.py IN.ply OUT.ply vertices|both

Needs numpy. Reads only files with exactly `float x, y, z` vertices and `uchar int`
triangle lists (as `linedraw subdivide` and the shared models write them).
"""

import os
import sys

import numpy as np


def spread(x):
    """The low 10 bits of each x, moved to every third bit."""
    x = x & 0x3FF
    x = (x | (x << 16)) & 0x30000FF
    x = (x | (x << 8)) & 0x300F00F
    x = (x | (x << 4)) & 0x30C30C3
    return (x | (x << 2)) & 0x9249249


def main(argv):
    if len(argv) != 4 or argv[3] not in ("vertices", "both"):
        sys.exit(__doc__)
    src, dst, mode = argv[1:]
    data = open(src, "rb").read()
    end = data.find(b"end_header\n")
    if not data.startswith(b"ply\n") or end < 0:
        sys.exit(f"{src}: not a PLY file")
    header = data[: end + len(b"end_header\n")].decode("ascii")
    lines = header.splitlines()
    props = [line for line in lines if line.startswith("property")]
    wanted = ["property float x", "property float y", "property float z"]
    if "format binary_little_endian 1.0" not in lines or props[:3] != wanted or len(props) != 4:
        sys.exit(f"{src}: only binary little-endian PLY with float x, y, z and one face list")
    nv = int(header.split("element vertex ")[1].split()[0])
    nf = int(header.split("element face ")[1].split()[0])
    body = len(header)
    pos = np.frombuffer(data, dtype="<f4", count=3 * nv, offset=body).reshape(nv, 3)
    record = np.dtype([("n", "u1"), ("v", "<i4", 3)])
    tris = np.frombuffer(data, dtype=record, count=nf, offset=body + 12 * nv)
    if (tris["n"] != 3).any():
        sys.exit(f"{src}: faces other than triangles")
    lo, hi = pos.min(0), pos.max(0)
    q = ((pos - lo) / max(float((hi - lo).max()), 1e-30) * 1023.999).astype(np.uint64)
    code = spread(q[:, 0]) | (spread(q[:, 1]) << 1) | (spread(q[:, 2]) << 2)
    order = np.argsort(code, kind="stable")
    new_id = np.empty(nv, np.int64)
    new_id[order] = np.arange(nv)
    faces = new_id[tris["v"].astype(np.int64)]
    if mode == "both":
        faces = faces[np.argsort(faces.min(1), kind="stable")]
    out = np.empty(nf, dtype=record)
    out["n"] = 3
    out["v"] = faces
    tmp = dst + ".tmp"
    with open(tmp, "wb") as f:
        f.write(header.encode("ascii"))
        f.write(pos[order].astype("<f4").tobytes())
        f.write(out.tobytes())
    os.replace(tmp, dst)


if __name__ == "__main__":
    main(sys.argv)
