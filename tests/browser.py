"""Headless Chromium for the tests that render the HTML viewer, written once: finding the browser
(with the suite's rule for a missing one), running it, and decoding the PNG screenshots it writes.

The rule: a test that needs Chromium skips when none is installed, unless
``OMPL_EXACT_REQUIRE_BROWSER=1`` (set by ``.ci/run``), in which case it fails.
"""

from __future__ import annotations

import os
import shutil
import struct
import subprocess
import zlib
from pathlib import Path

import numpy as np
import pytest

__all__ = ["CHROMIUM_NAMES", "chromium", "find_chromium", "read_png", "run_chromium", "screenshot"]

#: Executable names tried, in order.
CHROMIUM_NAMES = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")

#: Bound on one browser run [s]: a hung browser fails the test instead of stalling the suite.
TIMEOUT_S = 120


def find_chromium() -> str | None:
    """Path of the first Chromium on ``PATH`` (:data:`CHROMIUM_NAMES`), or ``None``."""
    for name in CHROMIUM_NAMES:
        path = shutil.which(name)
        if path:
            return path
    return None


def chromium() -> str:
    """The Chromium executable for a test; skips the test when there is none, or fails it when
    ``OMPL_EXACT_REQUIRE_BROWSER=1``."""
    path = find_chromium()
    if path is None:
        if os.environ.get("OMPL_EXACT_REQUIRE_BROWSER") == "1":
            pytest.fail(f"OMPL_EXACT_REQUIRE_BROWSER=1 but no Chromium found (tried {', '.join(CHROMIUM_NAMES)})")
        pytest.skip("Chromium not installed (apt-get install chromium)")
    return path


def run_chromium(executable: str, user_data_dir, *args: str, window: tuple[int, int] = (800, 600),
                 timeout: float = TIMEOUT_S) -> str:
    """Run headless Chromium with its own profile directory and a ``window`` [px] (width,
    height); its stdout (e.g. ``--dump-dom``). Fails the test on a non-zero exit, and after
    ``timeout`` [s]."""
    cmd = [
        executable,
        "--headless",
        "--no-sandbox",  # tests run as root in containers
        "--disable-gpu",
        # Software WebGL: headless Chromium picks SwiftShader itself here; saying so
        # explicitly keeps it working where the automatic fallback is disabled.
        "--use-angle=swiftshader",
        "--enable-unsafe-swiftshader",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--hide-scrollbars",
        f"--user-data-dir={user_data_dir}",
        f"--window-size={window[0]},{window[1]}",
        "--virtual-time-budget=5000",
        *args,
    ]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, f"chromium failed (rc={proc.returncode}):\n{proc.stderr[-3000:]}"
    return proc.stdout


def screenshot(executable: str, url: str, out_png, user_data_dir, window: tuple[int, int] = (800, 600)) -> np.ndarray:
    """Screenshot of ``url`` (with its fragment) written to ``out_png`` and decoded (:func:`read_png`)."""
    run_chromium(executable, user_data_dir, f"--screenshot={out_png}", url, window=window)
    assert os.path.exists(out_png), "chromium wrote no screenshot"
    return read_png(out_png)


def read_png(path) -> np.ndarray:
    """Decode an 8-bit, non-interlaced greyscale/RGB/RGBA PNG into an (h, w, 3) uint8 array."""
    raw = Path(path).read_bytes()
    assert raw[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, header = 8, b"", None
    while pos < len(raw):
        (length,) = struct.unpack(">I", raw[pos : pos + 4])
        kind, body = raw[pos + 4 : pos + 8], raw[pos + 8 : pos + 8 + length]
        pos += 12 + length
        if kind == b"IHDR":
            header = struct.unpack(">IIBBBBB", body)
        elif kind == b"IDAT":
            idat += body
        elif kind == b"IEND":
            break
    assert header is not None, "PNG without IHDR"
    w, h, depth, ctype, _, _, interlace = header
    channels = {0: 1, 2: 3, 4: 2, 6: 4}[ctype]
    assert depth == 8 and interlace == 0, f"unsupported PNG depth={depth} interlace={interlace}"
    data = zlib.decompress(idat)
    stride, ch = w * channels, channels
    rows, prev = [], bytes(stride)
    for y in range(h):
        ftype, line = data[y * (stride + 1)], data[y * (stride + 1) + 1 : (y + 1) * (stride + 1)]
        if ftype == 0:
            cur = bytearray(line)
        elif ftype == 2:
            cur = bytearray((a + b) & 0xFF for a, b in zip(line, prev))
        elif ftype == 1:
            cur = bytearray(line)
            for x in range(ch, stride):
                cur[x] = (cur[x] + cur[x - ch]) & 0xFF
        elif ftype == 3:
            cur = bytearray(line)
            for x in range(stride):
                cur[x] = (cur[x] + (((cur[x - ch] if x >= ch else 0) + prev[x]) >> 1)) & 0xFF
        elif ftype == 4:
            cur = bytearray(line)
            for x in range(stride):
                a = cur[x - ch] if x >= ch else 0
                b = prev[x]
                c = prev[x - ch] if x >= ch else 0
                p = a + b - c
                pa, pb, pc = abs(p - a), abs(p - b), abs(p - c)
                cur[x] = (cur[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else c)) & 0xFF
        else:
            raise AssertionError(f"bad PNG filter {ftype}")
        rows.append(bytes(cur))
        prev = cur
    img = np.frombuffer(b"".join(rows), np.uint8).reshape(h, w, channels)
    if channels < 3:
        img = np.repeat(img[:, :, :1], 3, axis=2)
    return img[:, :, :3]
