"""Landmark files of geometric morphometrics: TPS, NTS, CSV/TSV in; TPS and CSV out.

- **TPS** (Rohlf's tpsDig): per specimen ``LM=k`` (2-D) or ``LM3=k`` (3-D), then k lines of
  coordinates, then optional ``IMAGE=``, ``ID=``, ``SCALE=`` (coordinates are multiplied by
  it), ``COMMENT=``. ``CURVES=c`` blocks of ``POINTS=m`` semilandmarks are appended to the
  landmarks (``curves="keep"``) or rejected (``curves="reject"``). tpsDig writes missing
  landmarks as negative coordinates: in a 2-D file in image coordinates (fewer than a quarter
  of its landmarks have a negative coordinate) they are an error naming the specimen and the
  landmark; centred data such as Procrustes coordinates keeps its negatives
  (``negative_missing`` forces either reading).
- **NTS** (Rohlf's NTSYSpc): a header ``1 n[L] p[L] missing [missing-code] [DIM=d]`` (comments
  start with ``"`` or ``'``), optional row and column labels, then n × p values.
- **CSV/TSV**: one specimen per row, ``x1,y1,x2,y2,...`` (or with z), with an optional first
  column of ids and an optional header row (its names, ``x1 y1 z1``, tell the dimension); or the
  long form with a header ``specimen,landmark,x,y[,z]``, one landmark per row.

Values ``NA``, ``NaN``, ``?`` or empty cells are missing landmarks: an error naming specimen and
landmark (GPA needs complete configurations). References: F. J. Rohlf, *tpsDig* and *NTSYSpc*
documentation; geomorph's ``readland.tps`` and ``readland.nts`` (Adams, Collyer & Kaliontzopoulou).
"""

from __future__ import annotations

import csv
import os
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import KeyframeError
from ..output import AtomicFile

__all__ = ["Landmarks", "load_landmarks", "write_tps", "write_landmarks_csv",
           "LANDMARK_SUFFIXES", "is_landmark_file"]

LANDMARK_SUFFIXES = (".tps", ".nts", ".csv", ".tsv")
#: A 2-D TPS file with fewer landmarks than this share having a negative coordinate is in image
#: coordinates, where tpsDig writes missing landmarks as negative values.
IMAGE_NEGATIVE_SHARE = 0.25
_MISSING = {"na", "nan", "?", ""}


@dataclass(frozen=True)
class Landmarks:
    """Landmark configurations read from a file.

    Attributes
    ----------
    coords : ndarray, shape (n, k, d)
        n specimens of k landmarks in d = 2 or 3 dimensions, SCALE applied.
    ids : tuple of str
        One per specimen (the file's ids or labels, else ``"1"``, ``"2"``, ...).
    images : tuple of str
        TPS ``IMAGE=`` names ("" where none).
    n_curve_points : int
        How many of the k landmarks are curve semilandmarks (the last ones).
    path : Path or None
    """

    coords: np.ndarray
    ids: tuple[str, ...]
    images: tuple[str, ...] = ()
    n_curve_points: int = 0
    path: Path | None = None

    def __len__(self) -> int:
        return len(self.coords)

    @property
    def dim(self) -> int:
        return self.coords.shape[2]


def is_landmark_file(item) -> bool:
    """Whether ``item`` is a path to a landmark file (by its extension).

    Parameters
    ----------
    item : object

    Returns
    -------
    bool
    """
    return isinstance(item, str | os.PathLike) and Path(item).suffix.lower() in LANDMARK_SUFFIXES


def load_landmarks(path: str | os.PathLike, *, curves: str = "keep",
                   negative_missing: bool | None = None, dim: int | None = None) -> Landmarks:
    """Read a TPS, NTS or CSV/TSV landmark file (format by extension).

    Parameters
    ----------
    path : path
    curves : {"keep", "reject"}, default: "keep"
        TPS curve semilandmarks: appended to the landmarks, or an error.
    negative_missing : bool, optional
        Negative coordinates are missing landmarks (tpsDig's convention). Default: in 2-D TPS
        files in image coordinates (fewer than IMAGE_NEGATIVE_SHARE of the landmarks with a
        negative coordinate).
    dim : {2, 3}, optional
        The dimension, for CSV files without a header that could be either.

    Returns
    -------
    Landmarks

    Raises
    ------
    KeyframeError
        Unreadable file, inconsistent landmark counts, a missing landmark (naming specimen and
        landmark), curve points with ``curves="reject"``.
    """
    path = Path(path)
    name = path.name
    if curves not in ("keep", "reject"):
        raise KeyframeError(f"`curves` must be 'keep' or 'reject', got {curves!r}")
    suffix = path.suffix.lower()
    if suffix not in LANDMARK_SUFFIXES:
        raise KeyframeError(f"{name}: not a landmark file; use one of "
                            f"{', '.join(LANDMARK_SUFFIXES)}")
    try:
        text = path.read_text(errors="replace")
    except OSError as exc:
        raise KeyframeError(f"{name}: cannot be read ({exc.strerror})") from None
    if suffix == ".tps":
        out = _read_tps(text, name, curves, negative_missing)
    elif suffix == ".nts":
        out = _read_nts(text, name, dim)
    else:
        out = _read_table(text, name, "\t" if suffix == ".tsv" else ",", dim)
    coords = out[0]
    if len(coords) == 0:
        raise KeyframeError(f"{name}: no specimens found")
    if coords.shape[1] < 3:
        raise KeyframeError(f"{name}: {coords.shape[1]} landmarks per specimen; shapes need at "
                            "least 3")
    return Landmarks(coords, *out[1:], path=path)


def _number(token: str, name: str, where: str) -> float:
    if token.strip().lower() in _MISSING:
        raise KeyframeError(f"{name}: {where} is missing ({token.strip() or 'empty'}); "
                            "complete or drop that specimen")
    try:
        return float(token)
    except ValueError:
        raise KeyframeError(f"{name}: {where}: {token!r} is not a number") from None


def _check_complete(coords: np.ndarray, ids: Sequence[str], name: str,
                    negative_missing: bool) -> None:
    bad = ~np.isfinite(coords).all(axis=2)
    if negative_missing:
        bad |= (coords < 0).any(axis=2)
    if bad.any():
        s, k = (int(i) for i in np.argwhere(bad)[0])
        raise KeyframeError(f"{name}: specimen {ids[s]!r}, landmark {k + 1} is missing "
                            f"({', '.join(f'{v:g}' for v in coords[s, k])}); complete or drop "
                            "that specimen")


def _read_tps(text: str, name: str, curves: str, negative_missing: bool | None):
    lines = [ln.strip() for ln in text.splitlines()]
    specimens, ids, images, scales = [], [], [], []
    n_curve = None
    dim = None
    i = 0

    def points(count: int, d: int, what: str) -> list[list[float]]:
        nonlocal i
        rows = []
        for j in range(count):
            if i >= len(lines):
                raise KeyframeError(f"{name}: specimen {len(specimens) + 1}: the file ends "
                                    f"after {j} of {count} {what}")
            parts = lines[i].replace(",", " ").split()
            if len(parts) < d:
                raise KeyframeError(f"{name}: line {i + 1}: expected {d} coordinates, got "
                                    f"{lines[i]!r}")
            where = f"specimen {len(specimens) + 1}, {what[:-1]} {j + 1}"
            rows.append([_number(p, name, where) for p in parts[:d]])
            i += 1
        return rows

    while i < len(lines):
        line = lines[i]
        key, _, value = line.partition("=")
        key = key.strip().upper()
        if key in ("LM", "LM3"):
            d = 3 if key == "LM3" else 2
            if dim is not None and d != dim:
                raise KeyframeError(f"{name}: line {i + 1}: LM and LM3 specimens mixed")
            dim = d
            count = int(_number(value, name, f"line {i + 1}"))
            i += 1
            rows = points(count, d, "landmarks")
            curve_rows = []
            specimens.append(rows)
            ids.append(str(len(specimens)))
            images.append("")
            scales.append(1.0)
            while i < len(lines) and not lines[i].upper().startswith(("LM=", "LM3=")):
                k2, _, v2 = lines[i].partition("=")
                k2 = k2.strip().upper()
                if k2 == "CURVES":
                    if curves == "reject":
                        raise KeyframeError(
                            f"{name}: specimen {len(specimens)} has curves (semilandmarks); "
                            "use curves='keep' to append them to the landmarks")
                elif k2 == "POINTS":
                    i += 1
                    curve_rows += points(int(_number(v2, name, f"line {i}")), d, "curve points")
                    continue
                elif k2 == "ID":
                    ids[-1] = v2.strip()
                elif k2 == "IMAGE":
                    images[-1] = v2.strip()
                elif k2 == "SCALE":
                    scales[-1] = _number(v2, name, f"specimen {len(specimens)}, SCALE")
                i += 1
            specimens[-1] = rows + curve_rows
            if n_curve is None:
                n_curve = len(curve_rows)
        elif line == "" or key in ("COMMENT", "VARIABLES"):
            i += 1
        else:
            raise KeyframeError(f"{name}: line {i + 1}: expected LM= or LM3=, got {line[:40]!r}")
    counts = {len(s) for s in specimens}
    if len(counts) > 1:
        first = len(specimens[0])
        bad = next(j for j, s in enumerate(specimens) if len(s) != first)
        raise KeyframeError(f"{name}: specimen {ids[bad]!r} has {len(specimens[bad])} landmarks, "
                            f"expected {first} as in the first")
    coords = np.array(specimens, dtype=float).reshape(len(specimens), -1, dim or 2)
    if negative_missing is None:
        # Image coordinates (tpsDig: pixels, never negative) flag missing landmarks by negative
        # values; centred data (Procrustes coordinates) has negatives nearly everywhere.
        negative_share = float((coords < 0).any(axis=2).mean()) if coords.size else 0.0
        negative_missing = dim == 2 and negative_share < IMAGE_NEGATIVE_SHARE
    _check_complete(coords, ids, name, negative_missing)
    coords = coords * np.array(scales)[:, None, None]
    return coords, tuple(ids), tuple(images), n_curve or 0


def _read_nts(text: str, name: str, dim: int | None):
    tokens: list[str] = []
    for line in text.splitlines():
        line = line.strip()
        if not line or line[0] in "\"'":
            continue
        tokens += line.split()
    try:
        kind = int(tokens[0])
        rows_tok, cols_tok = tokens[1], tokens[2]
        missing = int(tokens[3])
    except (IndexError, ValueError):
        raise KeyframeError(f"{name}: expected an NTS header '1 n p 0 [DIM=d]'") from None
    if kind != 1:
        raise KeyframeError(f"{name}: NTS matrix type {kind}; only rectangular data (1) holds "
                            "landmarks")
    rest = tokens[4:]
    code = None
    if missing:
        code, rest = rest[0], rest[1:]
    d = dim
    while rest and rest[0].upper().startswith("DIM="):
        d = int(rest[0].split("=", 1)[1])
        rest = rest[1:]
    n, p = int(rows_tok.rstrip("Ll")), int(cols_tok.rstrip("Ll"))
    ids = [str(j + 1) for j in range(n)]
    if rows_tok[-1] in "Ll":
        ids, rest = rest[:n], rest[n:]
    if cols_tok[-1] in "Ll":
        rest = rest[p:]
    d = d or (3 if p % 3 == 0 and p % 2 else 2)
    if p % d:
        raise KeyframeError(f"{name}: {p} values per specimen is not a multiple of DIM={d}")
    if len(rest) < n * p:
        raise KeyframeError(f"{name}: {len(rest)} values, expected {n} × {p}")
    values = np.empty(n * p)
    for j, tok in enumerate(rest[: n * p]):
        s, v = divmod(j, p)
        where = f"specimen {ids[s]!r}, landmark {v // d + 1}"
        if code is not None and tok == code:
            raise KeyframeError(f"{name}: {where} is missing ({code}); complete or drop that "
                                "specimen")
        values[j] = _number(tok, name, where)
    coords = values.reshape(n, p // d, d)
    _check_complete(coords, ids, name, False)
    return coords, tuple(ids), (), 0


_AXIS = re.compile(r"^\s*([xyz])\s*_?\s*(\d+)\s*$", re.I)


def _read_table(text: str, name: str, delimiter: str, dim: int | None):
    rows = [r for r in csv.reader(text.splitlines(), delimiter=delimiter) if any(c.strip()
                                                                               for c in r)]
    if not rows:
        raise KeyframeError(f"{name}: no rows")

    def numeric(cell: str) -> bool:
        try:
            float(cell)
            return True
        except ValueError:
            return cell.strip().lower() in _MISSING

    # A header has names after its first cell (a first row "id,1.5,2.0,..." is data).
    header = None if all(numeric(c) for c in rows[0][1:]) else rows[0]
    body = rows[1:] if header is not None else rows
    names = [h.strip().lower() for h in header] if header else []
    if names[:2] == ["specimen", "landmark"]:  # the long form
        return _read_long(body, names, name)
    has_id = (bool(body) and not numeric(body[0][0])) or (
        header is not None and not _AXIS.match(header[0]))
    first = 1 if has_id else 0
    if header is not None:
        axes = {m.group(1).lower() for m in map(_AXIS.match, header[first:]) if m}
        if axes:
            dim = 3 if "z" in axes else 2
    n_values = len(body[0]) - first if body else 0
    if dim is None:
        if n_values % 2 == 0 and n_values % 3 == 0:
            raise KeyframeError(f"{name}: {n_values} values per row could be 2-D or 3-D; add a "
                                "header (x1,y1,...) or give dim")
        dim = 2 if n_values % 2 == 0 else 3
    if n_values % dim:
        raise KeyframeError(f"{name}: {n_values} values per row is not a multiple of {dim}")
    ids, values = [], []
    for r, row in enumerate(body):
        if len(row) != len(body[0]):
            raise KeyframeError(f"{name}: row {r + 1 + (header is not None)} has {len(row)} "
                                f"cells, expected {len(body[0])}")
        sid = row[0].strip() if has_id else str(r + 1)
        ids.append(sid)
        values.append([_number(c, name, f"specimen {sid!r}, landmark {j // dim + 1}")
                       for j, c in enumerate(row[first:])])
    coords = np.array(values, dtype=float).reshape(len(body), -1, dim)
    return coords, tuple(ids), (), 0


def _read_long(body: list[list[str]], names: list[str], name: str):
    dim = 3 if "z" in names else 2
    order: list[str] = []
    table: dict[str, dict[int, list[float]]] = {}
    for row in body:
        sid, lm = row[0].strip(), row[1].strip()
        where = f"specimen {sid!r}, landmark {lm}"
        k = int(_number(lm, name, where))
        if sid not in table:
            order.append(sid)
            table[sid] = {}
        table[sid][k] = [_number(c, name, where) for c in row[2 : 2 + dim]]
    ks = sorted(table[order[0]])
    coords = []
    for sid in order:
        if sorted(table[sid]) != ks:
            gone = sorted(set(ks) - set(table[sid])) or sorted(set(table[sid]) - set(ks))
            raise KeyframeError(f"{name}: specimen {sid!r}, landmark {gone[0]} is missing or "
                                "extra; every specimen needs the same landmarks")
        coords.append([table[sid][k] for k in ks])
    return np.array(coords, dtype=float), tuple(order), (), 0


# -- writing ------------------------------------------------------------------------------------
def _to_write(coords, ids) -> tuple[np.ndarray, list[str]]:
    """Configurations (n, k, 2 or 3) as floats, checked, and one id each (default 1, 2, ...)."""
    coords = np.asarray(coords, dtype=float)
    if coords.ndim != 3 or coords.shape[2] not in (2, 3):
        raise KeyframeError(f"landmark coordinates must have shape (n, k, 2 or 3), got "
                            f"{coords.shape}")
    ids = [str(i + 1) for i in range(len(coords))] if ids is None else [str(i) for i in ids]
    if len(ids) != len(coords):
        raise KeyframeError(f"{len(ids)} ids for {len(coords)} configurations")
    return coords, ids


def write_tps(path: str | os.PathLike, coords, ids: Sequence[str] | None = None, *,
              inputs=()) -> Path:
    """Write configurations (n, k, 2 or 3) as a TPS file (``LM=`` or ``LM3=``, ``ID=``),
    atomically; ``inputs`` are never overwritten.

    Parameters
    ----------
    path : path
    coords : array_like, shape (n, k, d)
    ids : sequence of str, optional
    inputs : iterable of paths, optional

    Returns
    -------
    Path
    """
    coords, ids = _to_write(coords, ids)
    key = "LM3" if coords.shape[2] == 3 else "LM"
    parts = []
    for sid, x in zip(ids, coords, strict=True):
        parts.append(f"{key}={len(x)}")
        parts += [" ".join(f"{v:.10g}" for v in row) for row in x]
        parts.append(f"ID={sid}")
    with AtomicFile(path, inputs=inputs) as tmp:
        tmp.write_text("\n".join(parts) + "\n")
    return Path(path)


def write_landmarks_csv(path: str | os.PathLike, coords, ids: Sequence[str] | None = None, *,
                        inputs=()) -> Path:
    """Write configurations (n, k, 2 or 3) as CSV (TSV for ``.tsv``): a header
    ``id,x1,y1[,z1],...`` and one specimen per row, atomically.

    Parameters
    ----------
    path : path
    coords : array_like, shape (n, k, d)
    ids : sequence of str, optional
    inputs : iterable of paths, optional

    Returns
    -------
    Path
    """
    coords, ids = _to_write(coords, ids)
    n, k, d = coords.shape
    delimiter = "\t" if Path(path).suffix.lower() == ".tsv" else ","
    with AtomicFile(path, inputs=inputs) as tmp, open(tmp, "w", newline="") as fh:
        w = csv.writer(fh, delimiter=delimiter)
        w.writerow(["id"] + [f"{a}{j + 1}" for j in range(k) for a in "xyz"[:d]])
        for sid, x in zip(ids, coords, strict=True):
            w.writerow([sid] + [f"{v:.10g}" for v in x.ravel()])
    return Path(path)
