"""Output formats of the benchmarks: Markdown tables (ours beside the paper's), JSON, CSV and PNG.

* :func:`md_table` — a GitHub Markdown table; :func:`fmt` formats numbers (``None`` → "–").
* :func:`write_json` / :func:`read_json` — the machine-readable result of an experiment
  (numpy scalars and arrays converted, NaN/inf written as ``null``).
* :func:`write_csv` — one row per summary line.
* :func:`figure` / :func:`save_png` — matplotlib with the Agg backend (no display needed);
  :func:`png_info` checks a file is a PNG (signature, IHDR chunk and its CRC) and returns its size.
* :func:`environment` — versions, host and CPU count recorded with every result.
* :func:`check_output_dir` — create ``--out`` and prove it is writable before any work starts.
"""

from __future__ import annotations

import csv
import datetime as _dt
import importlib.metadata
import json
import math
import os
import platform
import socket
import struct
import sys
import tempfile
import time
import zlib
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path

import numpy as np

from ompl_exact.errors import InvalidArgumentError

__all__ = ["md_table", "fmt", "ratio", "mean_std", "write_json", "read_json", "write_csv", "figure",
           "save_png", "png_info", "environment", "check_output_dir", "SCHEMA", "emit", "script_main", "progress"]

#: Schema tag of the experiment JSON files.
SCHEMA = "ompl-exact/bench/1"


def fmt(x, digits: int = 3, *, pct: bool = False, unit: str = "") -> str:
    """Format a number with ``digits`` significant digits; ``None``/NaN → "–"."""
    if x is None:
        return "–"
    if isinstance(x, str):
        return x
    x = float(x)
    if not math.isfinite(x):
        return "–"
    if pct:
        return f"{100 * x:.0f}%"
    if x == 0:
        s = "0"
    elif abs(x) >= 10 ** digits:
        s = f"{x:,.0f}"
    else:
        s = f"{x:.{digits}g}"
        if "e" in s:
            s = f"{x:.{digits - 1}e}"
    return s + unit


def ratio(a, b) -> float | None:
    """a / b, or None when undefined."""
    if a is None or b is None:
        return None
    a, b = float(a), float(b)
    if not (math.isfinite(a) and math.isfinite(b)) or b == 0:
        return None
    return a / b


def mean_std(values: Iterable[float]) -> tuple[float | None, float | None]:
    v = np.asarray([x for x in values if x is not None], dtype=float)
    v = v[np.isfinite(v)]
    if len(v) == 0:
        return None, None
    return float(v.mean()), float(v.std(ddof=1)) if len(v) > 1 else 0.0


def md_table(headers: Sequence[str], rows: Iterable[Sequence[object]], align: str | None = None) -> str:
    """A Markdown table; cells are converted with :func:`fmt` unless already strings."""
    head = "| " + " | ".join(headers) + " |"
    if align is None:
        align = "l" + "r" * (len(headers) - 1)
    sep = "|" + "|".join(":---" if a == "l" else "---:" if a == "r" else ":---:" for a in align) + "|"
    lines = [head, sep]
    for r in rows:
        cells = [c if isinstance(c, str) else fmt(c) for c in r]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _jsonable(obj):
    if isinstance(obj, Mapping):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return _jsonable(obj.tolist())
    if isinstance(obj, (np.bool_, bool)):
        return bool(obj)
    if isinstance(obj, (np.integer,)):
        return int(obj)
    if isinstance(obj, (float, np.floating)):
        x = float(obj)
        return x if math.isfinite(x) else None
    if isinstance(obj, Path):
        return str(obj)
    return obj


def write_json(path: Path, obj) -> Path:
    path = Path(path)
    tmp = path.with_suffix(path.suffix + ".tmp")
    tmp.write_text(json.dumps(_jsonable(obj), indent=1, allow_nan=False) + "\n")
    tmp.replace(path)
    return path


def read_json(path: Path):
    return json.loads(Path(path).read_text())


def write_csv(path: Path, rows: Sequence[Mapping[str, object]]) -> Path:
    """CSV with the union of the rows' keys as header (first-seen order)."""
    keys: list[str] = []
    for r in rows:
        for k in r:
            if k not in keys:
                keys.append(k)
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: ("" if r.get(k) is None else _jsonable(r.get(k))) for k in keys})
    return Path(path)


def figure(*args, **kwargs):
    """``matplotlib.pyplot.subplots`` on the Agg backend."""
    import matplotlib  # noqa: PLC0415

    matplotlib.use("Agg", force=True)
    import matplotlib.pyplot as plt  # noqa: PLC0415

    return plt.subplots(*args, **kwargs)


def save_png(fig, path: Path, dpi: int = 110) -> Path:
    import matplotlib.pyplot as plt  # noqa: PLC0415

    fig.tight_layout()
    fig.savefig(path, dpi=dpi, format="png")
    plt.close(fig)
    return Path(path)


PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def png_info(path: Path) -> tuple[int, int]:
    """(width, height) of a PNG file; raises ValueError unless the signature and the IHDR chunk
    (first chunk, 13 bytes, valid CRC, non-zero size) are right."""
    data = Path(path).read_bytes()[:33]
    if len(data) < 33 or data[:8] != PNG_SIGNATURE:
        raise ValueError(f"{path}: not a PNG file (bad signature)")
    length, kind = struct.unpack(">I4s", data[8:16])
    if kind != b"IHDR" or length != 13:
        raise ValueError(f"{path}: first chunk is {kind!r} of length {length}, expected IHDR of length 13")
    body = data[16:29]
    (crc,) = struct.unpack(">I", data[29:33])
    if zlib.crc32(kind + body) != crc:
        raise ValueError(f"{path}: IHDR CRC mismatch")
    width, height, depth, color = struct.unpack(">IIBB", body[:10])
    if width == 0 or height == 0:
        raise ValueError(f"{path}: zero image size {width}x{height}")
    return width, height


def _version(dist: str) -> str | None:
    try:
        return importlib.metadata.version(dist)
    except importlib.metadata.PackageNotFoundError:
        return None


def environment() -> dict:
    """Versions, host, CPU count and date (recorded with every result)."""
    return {
        "date": _dt.datetime.now().astimezone().isoformat(timespec="seconds"),
        "host": socket.gethostname(),
        "platform": platform.platform(),
        "cpu_count": os.cpu_count(),
        "python": sys.version.split()[0],
        "versions": {d: _version(d) for d in ("ompl-exact", "ompl", "pin", "coal", "numpy", "dask", "distributed",
                                              "matplotlib")},
        "command": _command_line(),
    }


def _command_line() -> str:
    """The command as a user would type it (``ompl-exact bench ...`` also for ``python -m``)."""
    if not sys.argv:
        return ""
    prog = Path(sys.argv[0]).name
    if prog in ("ompl-exact", "__main__.py") and "bench" in sys.argv[1:2]:
        prog = "ompl-exact"
    return " ".join([prog, *sys.argv[1:]])


def check_output_dir(out: Path | str) -> Path:
    """Create ``out`` (with parents) and check a file can be written there.

    Raises:
        InvalidArgumentError: it exists as a file, cannot be created, or is not writable.
    """
    out = Path(out)
    if out.exists() and not out.is_dir():
        raise InvalidArgumentError(f"--out {str(out)!r} exists and is not a directory")
    try:
        out.mkdir(parents=True, exist_ok=True)
        fd, name = tempfile.mkstemp(prefix=".write-test-", dir=out)
        os.close(fd)
        os.unlink(name)
    except OSError as exc:
        raise InvalidArgumentError(f"--out {str(out)!r} is not writable ({exc.strerror or exc})") from None
    return out


def progress(label: str, i: int, n: int, t0: float) -> None:
    """Progress of a long loop on stderr, about every 5 %: ``label: i/n (elapsed s)``."""
    if i == n or i % max(1, n // 20) == 0:
        sys.stderr.write(f"\r  {label}: {i}/{n} ({time.perf_counter() - t0:.0f} s)")
        if i == n:
            sys.stderr.write("\n")
        sys.stderr.flush()


def emit(text: str, out: Path | None) -> None:
    """Print a report (Markdown) and, when ``out`` is given, also write it there."""
    print(text, end="" if text.endswith("\n") else "\n")
    if out is not None:
        Path(out).write_text(text if text.endswith("\n") else text + "\n")


def script_main(main, prog: str) -> None:
    """Run a ``scripts/`` entry point: exit with its code; a typed error is one line and exit 2."""
    from ompl_exact.errors import OmplExactError  # noqa: PLC0415

    try:
        sys.exit(main())
    except OmplExactError as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        sys.exit(2)
