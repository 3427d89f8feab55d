"""Landmark files of geometric morphometrics: TPS, NTS, CSV/TSV in; TPS and CSV out.

- **TPS** (Rohlf's tpsDig): per specimen ``LM=k`` (2-D) or ``LM3=k`` (3-D), then k lines of
  coordinates, then optional ``IMAGE=``, ``ID=``, ``SCALE=`` (positive; coordinates are
  multiplied by it), ``COMMENT=``. ``CURVES=c`` blocks of ``POINTS=m`` semilandmarks are
  appended to the landmarks (``curves="keep"``) or rejected (``curves="reject"``). Negative
  coordinates are coordinates, as in geomorph's ``readland.tps``; tpsDig's convention of
  negatives for missing landmarks is ``negative_missing=True``. A coordinate line beyond the
  declared count, or three numbers under ``LM=``, is an error, never a silent drop.
- **NTS** (Rohlf's NTSYSpc): a header ``1 n[L] p[L] missing [missing-code] [DIM=d]`` (comments
  start with ``"`` or ``'``), optional row and column labels, then n × p values.
- **CSV/TSV**: one specimen per row, ``x1,y1,x2,y2,...`` (or with z), with an optional first
  column of ids and an optional header row (its names, ``x1 y1 z1``, tell the dimension); or the
  long form with a header ``specimen,landmark,x,y[,z]``, one landmark per row.

Values ``NA``, ``NaN``, ``?`` or empty cells are missing landmarks: an error naming specimen and
landmark (GPA needs complete configurations). A UTF-8 byte-order mark is ignored. Every count a
file declares is checked against what the file holds before anything is built.
References: F. J. Rohlf, *tpsDig* and *NTSYSpc* documentation; geomorph's ``readland.tps``
and ``readland.nts`` (Adams, Collyer & Kaliontzopoulou).
"""

from __future__ import annotations

import csv
import math
import os
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import InvalidInputError, LandmarkFileError
from ..output import AtomicFile
from .safe_read import read_regular_file

__all__ = ["Landmarks", "load_landmarks", "load_links", "load_groups", "write_tps",
           "write_landmarks_csv", "LANDMARK_SUFFIXES", "is_landmark_file"]

LANDMARK_SUFFIXES = (".tps", ".nts", ".csv", ".tsv")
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
    groups : tuple of str
        A CSV/TSV file's ``group`` column, one per specimen (empty where the file has none).
    """

    coords: np.ndarray
    ids: tuple[str, ...]
    images: tuple[str, ...] = ()
    n_curve_points: int = 0
    path: Path | None = None
    groups: tuple[str, ...] = ()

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
                   negative_missing: bool = False, dim: int | None = None) -> Landmarks:
    """Read a TPS, NTS or CSV/TSV landmark file (format by extension).

    Parameters
    ----------
    path : path
    curves : {"keep", "reject"}, default: "keep"
        TPS curve semilandmarks: appended to the landmarks, or an error.
    negative_missing : bool, default: False
        Negative coordinates are missing landmarks (tpsDig's convention for image
        coordinates). Off by default, as in geomorph's ``readland.tps`` (``negNA = FALSE``):
        real files have landmarks at the origin and negatives around it.
    dim : {2, 3}, optional
        The dimension, for CSV and NTS files that do not say it.

    Returns
    -------
    Landmarks

    Raises
    ------
    LandmarkFileError
        Unreadable file, a declared count that the file does not hold, inconsistent landmark
        counts, a missing landmark (naming specimen and landmark), curve points with
        ``curves="reject"``, anything ambiguous.
    """
    path = Path(path)
    name = path.name
    if curves not in ("keep", "reject"):
        raise InvalidInputError(f"`curves` must be 'keep' or 'reject', got {curves!r}")
    if dim is not None and dim not in (2, 3):
        raise InvalidInputError(f"`dim` must be 2 or 3, got {dim!r}")
    suffix = path.suffix.lower()
    if suffix not in LANDMARK_SUFFIXES:
        raise LandmarkFileError(f"{name}: not a landmark file; use one of "
                                f"{', '.join(LANDMARK_SUFFIXES)}")
    raw = read_regular_file(path, error=LandmarkFileError)
    # utf-8-sig drops the byte-order mark that Excel's "CSV UTF-8" writes.
    text = raw.decode("utf-8-sig", errors="replace")
    if suffix == ".tps":
        out = _read_tps(text, name, curves)
    elif suffix == ".nts":
        out = _read_nts(text, name, dim)
    else:
        out = _read_table(text, name, "\t" if suffix == ".tsv" else ",", dim)
    coords, ids = out[0], out[1]
    if len(coords) == 0:
        raise LandmarkFileError(f"{name}: no specimens found")
    if coords.shape[1] < 3:
        raise LandmarkFileError(f"{name}: {coords.shape[1]} landmarks per specimen; shapes "
                                "need at least 3")
    _check_complete(coords, ids, name, negative_missing)
    groups = out[4] if len(out) > 4 else ()
    return Landmarks(coords, *out[1:4], path=path, groups=groups)


def _number(token: str, name: str, where: str) -> float:
    if token.strip().lower() in _MISSING:
        raise LandmarkFileError(f"{name}: {where} is missing ({token.strip() or 'empty'}); "
                                "complete or drop that specimen")
    try:
        value = float(token)
    except ValueError:
        raise LandmarkFileError(f"{name}: {where}: {token.strip()!r} is not a number") from None
    if not math.isfinite(value):
        raise LandmarkFileError(f"{name}: {where}: {token.strip()!r} is not a finite number")
    return value


def _whole(token: str, name: str, where: str, lo: int = 0) -> int:
    """A count written in the file: a whole number at least ``lo``."""
    text = token.strip()
    if not re.fullmatch(r"[+-]?\d+", text):
        raise LandmarkFileError(f"{name}: {where}: {text!r} is not a whole number")
    value = int(text)
    if value < lo:
        raise LandmarkFileError(f"{name}: {where} is {value}; it must be at least {lo}")
    return value


def _check_complete(coords: np.ndarray, ids: Sequence[str], name: str,
                    negative_missing: bool) -> None:
    bad = ~np.isfinite(coords).all(axis=2)
    if negative_missing:
        bad |= (coords < 0).any(axis=2)
    if bad.any():
        s, k = (int(i) for i in np.argwhere(bad)[0])
        raise LandmarkFileError(
            f"{name}: specimen {ids[s]!r}, landmark {k + 1} is missing "
            f"({', '.join(f'{v:g}' for v in coords[s, k])}); complete or drop that specimen")


def _same_counts(counts: Sequence[int], ids: Sequence[str], name: str, what: str) -> None:
    """Every specimen has the most common count; the error names one that does not."""
    values, freq = np.unique(np.asarray(counts), return_counts=True)
    if len(values) <= 1:
        return
    usual = int(values[np.argmax(freq)])
    bad = next(j for j, c in enumerate(counts) if c != usual)
    others = int(freq.max())
    raise LandmarkFileError(f"{name}: specimen {ids[bad]!r} has {counts[bad]} {what}, "
                            f"{others} of the {len(counts)} specimens have {usual}")


_KEYWORD = re.compile(r"^([A-Za-z][A-Za-z0-9_]*)\s*=\s*(.*)$")
#: TPS keywords that start a specimen, and their dimension.
_TPS_START = {"LM": 2, "LM3": 3}


def _read_tps(text: str, name: str, curves: str):
    lines = [ln.strip() for ln in text.splitlines()]
    specimens: list[np.ndarray] = []
    ids: list[str] = []
    images: list[str] = []
    curve_counts: list[int] = []
    dim = None
    i = 0

    def points(count: int, d: int, what: str, label: str) -> np.ndarray:
        """``count`` coordinate lines of ``d`` numbers from line ``i`` on."""
        nonlocal i
        if count > len(lines) - i:
            raise LandmarkFileError(f"{name}: {label}: {count} {what} declared, the file has "
                                    f"{len(lines) - i} lines left")
        rows = np.empty((count, d))
        for j in range(count):
            parts = lines[i].replace(",", " ").split()
            where = f"{label}, {what[:-1]} {j + 1} (line {i + 1})"
            if len(parts) != d:
                hint = ("; 3-D specimens are written LM3=" if d == 2 and len(parts) == 3
                        else "; LM= may not match the number of lines" if _KEYWORD.match(
                            lines[i]) or not parts else "")
                raise LandmarkFileError(f"{name}: {where}: expected {d} coordinates, got "
                                        f"{lines[i][:40]!r}{hint}")
            rows[j] = [_number(p, name, where) for p in parts]
            i += 1
        return rows

    while i < len(lines):
        line = lines[i]
        match = _KEYWORD.match(line)
        key = match.group(1).upper() if match else None
        if key in _TPS_START:
            d = _TPS_START[key]
            if dim is not None and d != dim:
                raise LandmarkFileError(f"{name}: line {i + 1}: LM and LM3 specimens mixed")
            dim = d
            label = f"specimen {len(specimens) + 1}"
            count = _whole(match.group(2), name, f"line {i + 1} ({key}=)")
            i += 1
            rows = points(count, d, "landmarks", label)
            curve_rows = []
            sid, image, scale = str(len(specimens) + 1), "", 1.0
            while i < len(lines):
                inner = _KEYWORD.match(lines[i])
                k2 = inner.group(1).upper() if inner else None
                if k2 in _TPS_START:
                    break
                if inner is None:
                    if lines[i]:
                        raise LandmarkFileError(
                            f"{name}: line {i + 1}: {lines[i][:40]!r} after the {count} "
                            f"landmarks of {label} (its {key}={count} may be too small)")
                    i += 1
                    continue
                v2 = inner.group(2).strip()
                if k2 == "CURVES":
                    _whole(v2, name, f"line {i + 1} (CURVES=)")
                    if curves == "reject":
                        raise LandmarkFileError(
                            f"{name}: {label} has curves (semilandmarks); use curves='keep' "
                            "to append them to the landmarks")
                elif k2 == "POINTS":
                    m = _whole(v2, name, f"line {i + 1} (POINTS=)")
                    i += 1
                    curve_rows.append(points(m, d, "curve points", label))
                    continue
                elif k2 == "ID":
                    sid = v2
                elif k2 == "IMAGE":
                    image = v2
                elif k2 == "SCALE":
                    scale = _number(v2, name, f"line {i + 1} (SCALE= of {label})")
                    if scale <= 0:
                        raise LandmarkFileError(
                            f"{name}: line {i + 1}: SCALE={v2} for {label}; a scale must be "
                            "positive (a negative one would mirror the specimen)")
                i += 1  # other keywords (COMMENT=, VARIABLES=, ...) carry no coordinates
            all_rows = np.concatenate([rows, *curve_rows]) if curve_rows else rows
            specimens.append(all_rows * scale)
            ids.append(sid)
            images.append(image)
            curve_counts.append(sum(len(c) for c in curve_rows))
        elif line == "" or key is not None and not specimens and key in ("COMMENT",
                                                                           "VARIABLES"):
            i += 1
        else:
            raise LandmarkFileError(f"{name}: line {i + 1}: expected LM= or LM3=, got "
                                    f"{line[:40]!r}")
    if not specimens:
        return np.empty((0, 0, 2)), (), (), 0
    _same_counts([len(s) for s in specimens], ids, name, "landmarks")
    _same_counts(curve_counts, ids, name, "curve points")
    return np.stack(specimens), tuple(ids), tuple(images), curve_counts[0]


def _nts_size(token: str, name: str, what: str) -> tuple[int, bool]:
    """An NTS header count (``n`` or ``nL``: labels follow) and whether it is labelled."""
    labelled = token[-1:] in ("L", "l")
    return _whole(token[:-1] if labelled else token, name, f"NTS header, {what}", lo=1), labelled


def _read_nts(text: str, name: str, dim: int | None):
    tokens: list[str] = []
    for line in text.splitlines():
        line = line.strip()
        if not line or line[0] in "\"'":
            continue
        tokens += line.split()
    usage = "an NTS header is '1 n[L] p[L] missing [missing-code] [DIM=d]'"
    if len(tokens) < 4:
        raise LandmarkFileError(f"{name}: {usage}; the file has {len(tokens)} fields")
    kind = _whole(tokens[0], name, "NTS header, matrix type")
    if kind != 1:
        raise LandmarkFileError(f"{name}: NTS matrix type {kind}; only rectangular data (1) "
                                "holds landmarks")
    n, row_labels = _nts_size(tokens[1], name, "rows")
    p, col_labels = _nts_size(tokens[2], name, "columns")
    missing = _whole(tokens[3], name, "NTS header, missing-data flag")
    rest = tokens[4:]
    code = None
    if missing:
        if not rest:
            raise LandmarkFileError(f"{name}: the NTS header declares missing data but gives "
                                    "no missing-value code")
        code, rest = rest[0], rest[1:]
    d = dim
    while rest and rest[0].upper().startswith("DIM="):
        d = _whole(rest[0].split("=", 1)[1], name, "NTS header, DIM=")
        if d not in (2, 3):
            raise LandmarkFileError(f"{name}: NTS header DIM={d}; landmarks are 2-D or 3-D")
        rest = rest[1:]
    # Every declared count against the fields actually present, before anything is built.
    needed = n * row_labels + p * col_labels + n * p
    if needed > len(rest):
        raise LandmarkFileError(f"{name}: the NTS header declares {n} × {p} values"
                                f"{' and labels' if row_labels or col_labels else ''} "
                                f"({needed} fields), the file holds {len(rest)}")
    if needed < len(rest):
        raise LandmarkFileError(f"{name}: {len(rest) - needed} fields more than the NTS "
                                f"header's {n} × {p} values; check the header")
    ids = [str(j + 1) for j in range(n)]
    if row_labels:
        ids, rest = rest[:n], rest[n:]
    if col_labels:
        rest = rest[p:]
    if d is None:
        if p % 6 == 0:
            raise LandmarkFileError(f"{name}: {p} values per specimen could be 2-D or 3-D; add "
                                    "DIM=2 or DIM=3 to the header (or give dim)")
        d = 3 if p % 3 == 0 else 2
    if p % d:
        raise LandmarkFileError(f"{name}: {p} values per specimen is not a multiple of "
                                f"DIM={d}")
    try:
        if code is not None and code in rest:
            raise ValueError
        values = np.array(rest, dtype=float)
        if not np.all(np.isfinite(values)):
            raise ValueError
    except ValueError:  # find the first bad value, to name it
        for j, tok in enumerate(rest):
            s, v = divmod(j, p)
            where = f"specimen {ids[s]!r}, landmark {v // d + 1}"
            if code is not None and tok == code:
                raise LandmarkFileError(f"{name}: {where} is missing ({code}); complete or "
                                        "drop that specimen") from None
            _number(tok, name, where)
        raise
    return values.reshape(n, p // d, d), tuple(ids), (), 0


_AXIS = re.compile(r"^\s*([xyz])\s*_?\s*(\d+)\s*$", re.I)


def _numeric(cell: str) -> bool:
    try:
        float(cell)
        return True
    except ValueError:
        return cell.strip().lower() in _MISSING


def _read_table(text: str, name: str, delimiter: str, dim: int | None):
    rows = [(n + 1, r) for n, r in enumerate(csv.reader(text.splitlines(),
                                                        delimiter=delimiter))
            if any(c.strip() for c in r)]
    if not rows:
        raise LandmarkFileError(f"{name}: no rows")
    # A header has names after its first cell (a first row "id,1.5,2.0,..." is data).
    first_row = rows[0][1]
    header = None if all(_numeric(c) for c in first_row[1:]) else first_row
    body = rows[1:] if header is not None else rows
    if not body:
        raise LandmarkFileError(f"{name}: a header row and no specimens")
    names = [h.strip().lower() for h in header] if header else []
    if names[:2] == ["specimen", "landmark"]:  # the long form
        return _read_long(body, names, name)
    has_id = not _numeric(body[0][1][0]) or (header is not None
                                             and not _AXIS.match(header[0]))
    if not has_id and header is None and len(body) > 1:
        first = [c.strip() for _, c in ((n, r[0]) for n, r in body)]
        if all(re.fullmatch(r"\d+", c) for c in first) and (
                [int(c) for c in first] in (list(range(1, len(body) + 1)),
                                            list(range(len(body))))):
            raise LandmarkFileError(
                f"{name}: the first column counts {', '.join(first[:3])}, ...: specimen ids "
                "or coordinates? Add a header row (id,x1,y1,...)")
    start = 1 if has_id else 0
    width = len(header) if header is not None else len(body[0][1])
    # A "group" column (a header cell named so, after the id) holds each specimen's group.
    group_col = next((c for c in range(start, len(names)) if names[c] == "group"), None)
    if group_col is not None:
        keep = [c for c in range(width) if c != group_col]
        header = [header[c] for c in keep]
        groups = tuple(r[group_col].strip() if len(r) == width else "" for _, r in body)
        body = [(n, [r[c] for c in keep] if len(r) == width else r) for n, r in body]
        width -= 1
    if header is not None:
        axes = {m.group(1).lower() for m in map(_AXIS.match, header[start:]) if m}
        if axes:
            dim = 3 if "z" in axes else 2
    n_values = width - start
    if dim is None:
        if n_values % 6 == 0:
            raise LandmarkFileError(f"{name}: {n_values} values per row could be 2-D or 3-D; "
                                    "add a header (x1,y1,...) or give dim")
        dim = 2 if n_values % 2 == 0 else 3
    if n_values <= 0 or n_values % dim:
        raise LandmarkFileError(f"{name}: {n_values} values per row is not a multiple of "
                                f"{dim}")
    ids, values = [], []
    for line, row in body:
        sid = row[0].strip() if has_id else str(len(ids) + 1)
        if len(row) != width:
            raise LandmarkFileError(f"{name}: line {line} (specimen {sid!r}) has {len(row)} "
                                    f"cells, expected {width}")
        ids.append(sid)
        values.append([_number(c, name, f"specimen {sid!r}, landmark {j // dim + 1}")
                       for j, c in enumerate(row[start:])])
    coords = np.array(values, dtype=float).reshape(len(body), -1, dim)
    if group_col is not None:
        missing = [i for i, g in zip(ids, groups, strict=True) if not g]
        if missing:
            raise LandmarkFileError(f"{name}: specimen {missing[0]!r} has no group")
        return coords, tuple(ids), (), 0, groups
    return coords, tuple(ids), (), 0


def _read_long(body: list[tuple[int, list[str]]], names: list[str], name: str):
    dim = 3 if "z" in names else 2
    order: list[str] = []
    table: dict[str, dict[int, list[float]]] = {}
    seen: dict[tuple[str, int], int] = {}
    for line, row in body:
        if len(row) < 2 + dim:
            raise LandmarkFileError(f"{name}: line {line} has {len(row)} cells, expected "
                                    f"{2 + dim} (specimen, landmark, {', '.join('xyz'[:dim])})")
        sid, lm = row[0].strip(), row[1].strip()
        where = f"line {line} (specimen {sid!r}, landmark {lm})"
        k = _whole(lm, name, where, lo=1)
        if (sid, k) in seen:
            raise LandmarkFileError(f"{name}: specimen {sid!r}, landmark {k} appears twice "
                                    f"(lines {seen[sid, k]} and {line})")
        seen[sid, k] = line
        if sid not in table:
            order.append(sid)
            table[sid] = {}
        table[sid][k] = [_number(c, name, where) for c in row[2 : 2 + dim]]
    ks = sorted(table[order[0]])
    coords = []
    for sid in order:
        if sorted(table[sid]) != ks:
            gone = sorted(set(ks) - set(table[sid])) or sorted(set(table[sid]) - set(ks))
            raise LandmarkFileError(f"{name}: specimen {sid!r}, landmark {gone[0]} is missing "
                                    "or extra; every specimen needs the same landmarks")
        coords.append([table[sid][k] for k in ks])
    return np.array(coords, dtype=float), tuple(order), (), 0


# -- writing ------------------------------------------------------------------------------------
def _to_write(coords, ids) -> tuple[np.ndarray, list[str]]:
    """Configurations (n, k, 2 or 3) as floats, checked, and one id each (default 1, 2, ...)."""
    coords = np.asarray(coords, dtype=float)
    if coords.ndim != 3 or coords.shape[2] not in (2, 3):
        raise InvalidInputError(f"landmark coordinates must have shape (n, k, 2 or 3), got "
                            f"{coords.shape}")
    ids = [str(i + 1) for i in range(len(coords))] if ids is None else [str(i) for i in ids]
    if len(ids) != len(coords):
        raise InvalidInputError(f"{len(ids)} ids for {len(coords)} configurations")
    if not np.all(np.isfinite(coords)):
        raise InvalidInputError("landmark coordinates must be finite")
    # One id per line in a TPS file: line breaks in a name (a file name, say) are escaped.
    ids = [i.replace("\r", "\\r").replace("\n", "\\n") for i in ids]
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
        parts += [" ".join(map(repr, row.tolist())) for row in x]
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
            w.writerow([sid] + list(map(repr, x.ravel().tolist())))
    return Path(path)


def load_links(path: str | os.PathLike, n_landmarks: int) -> np.ndarray:
    """Links to draw between landmarks, as in geomorph: one pair of landmark numbers (from 1)
    per line, separated by spaces, commas or tabs; ``#`` starts a comment.

    Parameters
    ----------
    path : path
    n_landmarks : int

    Returns
    -------
    ndarray of int, shape (L, 2)
        From 0.
    """
    path = Path(path)
    text = read_regular_file(path, label=str(path)).decode("utf-8-sig", errors="replace")
    pairs = []
    for n, line in enumerate(text.splitlines(), start=1):
        line = line.split("#", 1)[0].replace(",", " ").strip()
        if not line:
            continue
        parts = line.split()
        try:
            a, b = (int(p) for p in parts)
        except ValueError:
            raise LandmarkFileError(f"{path.name}: line {n}: expected two landmark numbers, got "
                                f"{line!r}") from None
        for v in (a, b):
            if not 1 <= v <= n_landmarks:
                raise LandmarkFileError(f"{path.name}: line {n}: landmark {v} out of "
                                        f"1..{n_landmarks}")
        pairs.append((a - 1, b - 1))
    return np.array(pairs, dtype=np.int64).reshape(-1, 2)


def load_groups(path: str | os.PathLike) -> dict[str, str]:
    """A group per specimen from a CSV/TSV file of rows ``id,group`` (a header row
    ``id,group``, in any case, is skipped; ``#`` starts a comment), as in geomorph's
    classifier tables.

    Parameters
    ----------
    path : path

    Returns
    -------
    dict of str to str
        Specimen id to group, in file order.

    Raises
    ------
    LandmarkFileError
        A row without exactly two cells, an empty cell, or an id given twice (naming the line).
    """
    path = Path(path)
    text = read_regular_file(path, label=str(path)).decode("utf-8-sig", errors="replace")
    delimiter = "\t" if path.suffix.lower() == ".tsv" else ","
    groups: dict[str, str] = {}
    for n, line in enumerate(text.splitlines(), start=1):
        line = line.split("#", 1)[0].strip()
        if not line:
            continue
        cells = [c.strip().strip('"') for c in line.split(delimiter)]
        if len(cells) != 2 or not all(cells):
            raise LandmarkFileError(f"{path.name}: line {n}: expected 'id{delimiter}group', "
                                    f"got {line[:60]!r}")
        if not groups and [c.lower() for c in cells] == ["id", "group"]:
            continue
        if cells[0] in groups:
            raise LandmarkFileError(f"{path.name}: line {n}: specimen {cells[0]!r} is listed "
                                    "twice")
        groups[cells[0]] = cells[1]
    if not groups:
        raise LandmarkFileError(f"{path.name}: no 'id,group' rows")
    return groups
