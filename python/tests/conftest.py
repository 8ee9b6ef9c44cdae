"""Shared fixtures: the shared models, the `linedraw` binary, a tiny PNG reader."""

import os
import struct
import subprocess
import zlib
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


def _require(env):
    return os.environ.get(env) == "1"


def models_dir():
    """The shared test meshes: $LINEDRAW_MODELS, else ../shared/models beside the repo."""
    env = os.environ.get("LINEDRAW_MODELS")
    d = Path(env) if env else REPO.parent / "shared" / "models"
    return d if d.is_dir() else None


def model(name):
    """Path of a shared model; skips (or fails with LINEDRAW_REQUIRE_MODELS=1) when absent."""
    d = models_dir()
    p = d / name if d else None
    if p is None or not p.is_file():
        msg = f"shared model {name} not found (set LINEDRAW_MODELS)"
        if _require("LINEDRAW_REQUIRE_MODELS"):
            pytest.fail(msg)
        pytest.skip(msg)
    return p


def linedraw_bin():
    """The `linedraw` binary: $LINEDRAW_BIN, else target/release/linedraw of the repo."""
    env = os.environ.get("LINEDRAW_BIN")
    p = Path(env) if env else REPO / "target" / "release" / "linedraw"
    if not p.is_file():
        msg = f"linedraw binary not found at {p} (build it, or set LINEDRAW_BIN)"
        if _require("LINEDRAW_REQUIRE_PYTHON"):
            pytest.fail(msg)
        pytest.skip(msg)
    return p


def run_cli(*args, cwd=None):
    """Runs `linedraw ARGS...`; returns stdout bytes, failing the test on a non-zero exit."""
    r = subprocess.run(
        [str(linedraw_bin()), *map(str, args)],
        capture_output=True,
        cwd=cwd,
        timeout=600,
    )
    if r.returncode != 0:
        pytest.fail(f"linedraw {' '.join(map(str, args))} failed: {r.stderr.decode()}")
    return r.stdout


def need(module):
    """Imports an optional module; skips without it unless LINEDRAW_REQUIRE_PYTHON=1."""
    try:
        return __import__(module)
    except ImportError:
        if _require("LINEDRAW_REQUIRE_PYTHON"):
            pytest.fail(f"{module} is not installed (LINEDRAW_REQUIRE_PYTHON=1)")
        pytest.skip(f"{module} is not installed")


def decode_png(data):
    """Decodes an 8-bit RGB or RGBA, non-interlaced PNG to (width, height, channels, rows of
    bytes), by zlib and the five PNG filters (an independent reader of the encoder's output)."""
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    pos, idat, width = 8, b"", None
    while pos < len(data):
        (length,) = struct.unpack(">I", data[pos : pos + 4])
        kind = data[pos + 4 : pos + 8]
        body = data[pos + 8 : pos + 8 + length]
        pos += 12 + length
        if kind == b"IHDR":
            width, height, depth, colour, _, _, interlace = struct.unpack(">IIBBBBB", body)
            assert depth == 8 and colour in (2, 6) and interlace == 0
            channels = 3 if colour == 2 else 4
        elif kind == b"IDAT":
            idat += body
        elif kind == b"IEND":
            break
    raw = zlib.decompress(idat)
    stride = width * channels
    rows, prev = [], bytearray(stride)
    for y in range(height):
        f = raw[y * (stride + 1)]
        line = bytearray(raw[y * (stride + 1) + 1 : (y + 1) * (stride + 1)])
        for i in range(stride):
            a = line[i - channels] if i >= channels else 0
            b = prev[i]
            c = prev[i - channels] if i >= channels else 0
            if f == 1:
                line[i] = (line[i] + a) & 255
            elif f == 2:
                line[i] = (line[i] + b) & 255
            elif f == 3:
                line[i] = (line[i] + (a + b) // 2) & 255
            elif f == 4:
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                pr = a if pa <= pb and pa <= pc else (b if pb <= pc else c)
                line[i] = (line[i] + pr) & 255
            else:
                assert f == 0, f"PNG filter {f}"
        rows.append(bytes(line))
        prev = line
    return width, height, channels, rows
