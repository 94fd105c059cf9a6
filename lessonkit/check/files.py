"""Text trajectory files: TUM, the check's CSV, KITTI poses and EuRoC ground truth.

Every reader keeps, for each row, the file's line number (1-based, comments and blank lines counted)
so that an error or an excluded row names the line a person can open in an editor. Bytes that are not
text, a row that is not the expected count of numbers, an empty field: each is a :class:`CheckError`
naming the file and the line.

* **TUM** ``timestamp tx ty tz qx qy qz qw`` per line, ``#`` comments: poses only.
* **CSV** (one header line, comma separated; documented in :mod:`lessonkit.check.readers`).
* **KITTI** ``r11 r12 r13 tx r21 r22 r23 ty r31 r32 r33 tz`` per line (a 3x4 pose matrix, row-major), no
  stamps: line k gets the stamp k, so two KITTI files pair by line (as evo_ape kitti does).
* **EuRoC** ground truth (``state_groundtruth_estimate0/data.csv``): comma separated, ``#`` header,
  ``timestamp [ns], p_x, p_y, p_z, q_w, q_x, q_y, q_z, ...`` (at least 8 columns), read as evo reads it:
  stamps divided by 1e9, the quaternion reordered from ``w x y z``.
"""
from __future__ import annotations

import os
import warnings

import numpy as np

from .track import DIMS, CheckError, Track

__all__ = ["read_tum_track", "read_csv_track", "read_kitti_track", "read_euroc_track", "sniff_format",
           "TEXT_FORMATS"]

TEXT_FORMATS = ("tum", "csv", "kitti", "euroc")
PANDAS_MIN_BYTES = 4 << 20   # pandas' parser pays for its import only on files this large
_TIME_NAMES = ("t", "time", "timestamp", "stamp")


def _error(msg):
    return CheckError(msg)


def _read_bytes(path):
    with open(path, "rb") as fh:
        return fh.read()


def _lines(data):
    return data.split(b"\n")


def _is_data(line):
    s = line.strip()
    return bool(s) and not s.startswith(b"#")


def sniff_format(path):
    """``'tum' | 'csv' | 'kitti' | 'euroc'`` from a text file's first lines, or a CheckError that asks
    for ``--format``."""
    with open(path, "rb") as fh:
        head = fh.read(64 * 1024)
    lines = _lines(head)
    first = next((ln for ln in lines if ln.strip()), b"")
    if first.lstrip().startswith(b"#") and b"," in first and (b"p_RS_R_x" in first or b"timestamp" in first.lower()):
        return "euroc"
    data = next((ln for ln in lines if _is_data(ln)), None)
    if data is None:
        raise _error(f"{path}: holds no data lines")
    try:
        text = data.decode("utf-8").strip()
    except UnicodeDecodeError:
        raise _error(f"{path}: line {lines.index(data) + 1} is not text (not a TUM, CSV, KITTI or EuRoC file)") from None
    if "," in text:
        if any(c.isalpha() for c in text.replace("nan", "").replace("e", "").replace("E", "")):
            return "csv"
        return "euroc"
    n = len(text.split())
    if n == 8:
        return "tum"
    if n == 12:
        return "kitti"
    raise _error(f"{path}: cannot tell the format from line {lines.index(data) + 1} ({n} whitespace-separated "
                 f"fields; TUM has 8, KITTI 12): name it with --format")


def _fast(body, sep, ncols):
    """The numbers of ``body`` as (rows, ncols), or None when it is not a clean table (numpy's C parser)."""
    if not body.strip():
        return np.empty((0, ncols))
    if sep == b",":
        nrows = sum(1 for ln in _lines(body) if ln.strip())
        if b",," in body or b",\n" in body or body.rstrip().endswith(b",") or body.count(b",") != nrows * (ncols - 1):
            return None
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        try:
            vals = np.fromstring(body.replace(b",", b" ").decode("ascii"), dtype=float, sep=" ")
        except (ValueError, DeprecationWarning, UnicodeDecodeError):
            return None
    if vals.size % ncols:
        return None
    if sep != b"," and any(len(ln.split()) != ncols for ln in _lines(body) if ln.strip()):
        return None
    return vals.reshape(-1, ncols)


def _pandas(path, skip, sep, ncols):
    try:
        import pandas as pd
    except ImportError:
        return None
    try:
        df = pd.read_csv(path, comment="#", header=None, skiprows=skip, dtype=float, engine="c",
                         sep="," if sep == b"," else r"\s+", keep_default_na=False,
                         na_values=["nan", "NaN", "NAN"], skip_blank_lines=True)
    except Exception:  # noqa: BLE001 - any complaint: the line-by-line parser below names the line
        return None
    return df.to_numpy(dtype=float) if df.shape[1] == ncols else None


def read_table(path, *, skip=0, sep=None, ncols, what, min_cols=None):
    """``(values (N, ncols), line numbers (N,))`` of a numeric text table after ``skip`` lines.

    ``sep`` b"," or None (whitespace). ``min_cols``: accept rows of at least that many columns, all
    rows alike, and return the first ``ncols`` (EuRoC). Comment (``#``) and blank lines are skipped.
    """
    sepb = b"," if sep == "," else None
    data = _read_bytes(path)
    lines = _lines(data)
    body_lines = lines[skip:]
    numbers = [k for k, ln in enumerate(body_lines, skip + 1) if _is_data(ln)]
    body = b"\n".join(body_lines[k - skip - 1] for k in numbers) if (b"#" in data or b"\n\n" in data or b"\r" in data) \
        else b"\n".join(body_lines)
    raw = None
    if min_cols is None:
        if os.path.getsize(path) >= PANDAS_MIN_BYTES:
            raw = _pandas(path, skip, sepb, ncols)
        if raw is None:
            raw = _fast(body, sepb, ncols)
    if raw is None or raw.shape[0] != len(numbers):
        raw = _slow(path, body_lines, numbers, skip, sepb, ncols if min_cols is None else None, what, min_cols)
    if raw.shape[0] == 0:
        raise _error(f"{path}: holds no data lines")
    return raw[:, :ncols], np.asarray(numbers, dtype=np.int64)


def _slow(path, body_lines, numbers, skip, sepb, ncols, what, min_cols):
    """Parse line by line; the first line that is not numbers is a CheckError naming it."""
    rows, width = [], None
    kind = "comma-separated" if sepb == b"," else "whitespace-separated"
    for k in numbers:
        raw = body_lines[k - skip - 1]
        try:
            text = raw.decode("utf-8").strip()
        except UnicodeDecodeError:
            raise _error(f"{path}: line {k} is not text (expected {what})") from None
        fields = text.split(",") if sepb == b"," else text.split()
        want = ncols if ncols is not None else (width or len(fields))
        if len(fields) != want or (min_cols is not None and len(fields) < min_cols):
            need = f"at least {min_cols}" if min_cols is not None and width is None else str(want)
            raise _error(f"{path}: line {k}: expected {need} {kind} numbers ({what}), got {len(fields)} field(s): "
                         f"{text[:60]!r}")
        try:
            rows.append([float(f) for f in fields])
        except ValueError:
            bad = next(f for f in fields if not _is_float(f))
            raise _error(f"{path}: line {k}: {bad.strip()[:30]!r} is not a number (expected {what})") from None
        width = len(fields)
    return np.asarray(rows, dtype=float).reshape(len(rows), width or (ncols or 0))


def _is_float(s):
    try:
        float(s)
    except ValueError:
        return False
    return True


# ------------------------------------------------------------------------------------------------
def read_tum_track(path):
    """A TUM file (``timestamp tx ty tz qx qy qz qw``): poses only, no covariance."""
    raw, lines = read_table(path, ncols=8, what="timestamp tx ty tz qx qy qz qw")
    return Track(t=raw[:, 0].copy(), p=raw[:, 1:4].copy(), q=raw[:, 4:8].copy(), source=str(path), kind="tum",
                 index=lines, where="line", meta={"file": str(path), "format": "tum"})


def read_kitti_track(path):
    """A KITTI pose file (3x4 matrix per line, row-major); line k (from 0) is stamped k seconds."""
    from scipy.spatial.transform import Rotation

    raw, lines = read_table(path, ncols=12, what="a 3x4 pose matrix, row-major (KITTI)")
    M = raw.reshape(-1, 3, 4)
    R = M[:, :, :3]
    det = np.linalg.det(R)
    bad = np.flatnonzero(~np.isfinite(det) | (np.abs(det - 1.0) > 1e-3))
    if bad.size:
        raise _error(f"{path}: line {lines[bad[0]]}: the rotation part is not a rotation (determinant "
                     f"{det[bad[0]]:.6g}, expected 1)")
    q = Rotation.from_matrix(R).as_quat()
    return Track(t=np.arange(len(M), dtype=float), p=M[:, :, 3].copy(), q=q, source=str(path), kind="kitti",
                 index=lines, where="line", meta={"file": str(path), "format": "kitti"})


def read_euroc_track(path):
    """EuRoC ground truth CSV: ``timestamp [ns], p (3), q (w x y z), ...``, read as evo reads it."""
    raw, lines = read_table(path, sep=",", ncols=8, min_cols=8,
                            what="EuRoC: timestamp [ns], p_x, p_y, p_z, q_w, q_x, q_y, q_z, ...")
    return Track(t=np.divide(raw[:, 0], 1e9), p=raw[:, 1:4].copy(), q=raw[:, [5, 6, 7, 4]].copy(), source=str(path),
                 kind="euroc", index=lines, where="line", meta={"file": str(path), "format": "euroc"})


def read_csv_track(path, *, innovations_only=False):
    """A CSV file with the header documented in :mod:`lessonkit.check.readers`.

    ``innovations_only``: a CSV of innovations alone (``t, nu_0 .., S_i_j ..``, no pose columns), the
    ``--innovations`` file that carries NIS beside a bag (ROS has no standard message for innovations).
    """
    data = _read_bytes(path)
    header, skip = None, 0
    for raw in _lines(data):
        skip += 1
        if _is_data(raw):
            try:
                header = [c.strip().lower() for c in raw.decode("utf-8").strip().split(",")]
            except UnicodeDecodeError:
                raise _error(f"{path}: line {skip} (the CSV header) is not text") from None
            break
    if header is None:
        raise _error(f"{path}: empty CSV (no header line)")
    col = {name: i for i, name in enumerate(header)}
    if len(col) != len(header):
        raise _error(f"{path}: duplicate column names in the header")
    tname = next((n for n in _TIME_NAMES if n in col), None)
    if innovations_only:
        if tname is None or not any(n.startswith("nu_") for n in col):
            raise _error(f"{path}: an innovations CSV needs t (or time/timestamp), nu_0 .. and S_i_j columns; "
                         f"got {', '.join(header)}")
        extra = [n for n in col if n != tname and not n.startswith(("nu_", "s_"))]
        if extra:
            raise _error(f"{path}: an innovations CSV holds only t, nu_* and S_*_* columns; got {', '.join(extra)}")
    elif tname is None or "x" not in col or "y" not in col:
        raise _error(f"{path}: the CSV header needs t (or time/timestamp), x and y; got {', '.join(header)}")
    known = set(_TIME_NAMES) | {"x", "y", "z", "qx", "qy", "qz", "qw", "yaw"}
    cov_cols, nu_cols, s_cols = {}, {}, {}
    for name, i in col.items():
        if name.startswith("cov_"):
            parts = name[4:].split("_")
            if len(parts) != 2 or parts[0] not in DIMS or parts[1] not in DIMS:
                raise _error(f"{path}: column {name!r}: expected cov_<a>_<b> with a, b in {' '.join(DIMS)}")
            a, b = DIMS.index(parts[0]), DIMS.index(parts[1])
            key = (min(a, b), max(a, b))
            if key in cov_cols:
                raise _error(f"{path}: column {name!r} repeats covariance entry {DIMS[key[0]]}/{DIMS[key[1]]}")
            cov_cols[key] = i
        elif name.startswith("nu_") and name[3:].isdigit():
            nu_cols[int(name[3:])] = i
        elif name.startswith("s_") and len(name.split("_")) == 3:
            _, a, b = name.split("_")
            if not (a.isdigit() and b.isdigit()):
                raise _error(f"{path}: column {name!r}: expected S_<i>_<j> with integer indices")
            s_cols[(min(int(a), int(b)), max(int(a), int(b)))] = i
        elif name not in known:
            raise _error(f"{path}: unknown column {name!r} (the CSV columns are listed by `lessonkit check --help`)")
    raw, lines = read_table(path, skip=skip, sep=",", ncols=len(header), what=f"the {len(header)} header columns")
    N = raw.shape[0]
    t = raw[:, col[tname]].copy()
    p = np.zeros((N, 3))
    if not innovations_only:
        p[:, 0], p[:, 1] = raw[:, col["x"]], raw[:, col["y"]]
    if "z" in col:
        p[:, 2] = raw[:, col["z"]]
    q = None
    if all(k in col for k in ("qx", "qy", "qz", "qw")):
        q = raw[:, [col["qx"], col["qy"], col["qz"], col["qw"]]].copy()
    elif "yaw" in col:
        half = raw[:, col["yaw"]] / 2.0
        q = np.column_stack([np.zeros(N), np.zeros(N), np.sin(half), np.cos(half)])
    elif any(k in col for k in ("qx", "qy", "qz", "qw")):
        raise _error(f"{path}: an orientation needs all four of qx, qy, qz, qw (or a yaw column)")
    cov = covered = None
    if cov_cols:
        covered = np.zeros(6, dtype=bool)
        for (a, b) in cov_cols:
            if a == b:
                covered[a] = True
        for (a, b) in cov_cols:
            if a != b and not (covered[a] and covered[b]):
                raise _error(f"{path}: cov_{DIMS[a]}_{DIMS[b]} given without both variances "
                             f"cov_{DIMS[a]}_{DIMS[a]} and cov_{DIMS[b]}_{DIMS[b]}")
        if q is None and covered[3:].any():
            raise _error(f"{path}: orientation covariance given but no orientation (qx..qw or yaw)")
        cov = np.zeros((N, 6, 6))
        for (a, b), i in cov_cols.items():
            cov[:, a, b] = cov[:, b, a] = raw[:, i]
    nu = S = None
    if nu_cols:
        m = len(nu_cols)
        if sorted(nu_cols) != list(range(m)):
            raise _error(f"{path}: innovation columns must be nu_0 ... nu_{m - 1}")
        need = {(i, j) for i in range(m) for j in range(i, m)}
        if set(s_cols) != need:
            raise _error(f"{path}: innovations nu_0..nu_{m - 1} need the upper triangle S_i_j (i <= j) of "
                         f"their covariance; missing {sorted(need - set(s_cols))}")
        nu = raw[:, [nu_cols[i] for i in range(m)]].copy()
        S = np.zeros((N, m, m))
        for (i, j), c in s_cols.items():
            S[:, i, j] = S[:, j, i] = raw[:, c]
    elif s_cols:
        raise _error(f"{path}: S_i_j columns given without innovations nu_0 ...")
    meta = {"file": str(path), "format": "csv"}
    if innovations_only:
        return Track(t=t, p=p, nu=nu, S=S, source=str(path), kind="innovations csv", index=lines, where="line",
                     meta=meta)
    return Track(t=t, p=p, q=q, cov=cov, covered=covered, nu=nu, S=S, source=str(path), kind="csv", index=lines,
                 where="line", meta=meta)
