"""Key points from a CSV (or whitespace / tab / semicolon separated) text file or a ``.npy`` array.

``splineview render points.csv --kind catmull-rom`` reads its keys here and frames them with
:meth:`viewer.scene.Scene.from_points`. Errors are ``ValueError`` whose message starts with
the file name and, for text files, the line: ``points.csv:7: column 2: expected a number,
got 'abc'``.

Text files: one point per line, 2 or 3 numbers; the separator (``,`` ``;`` tab or
whitespace) is taken from the first data line; one header line (``x,y`` ...) may come
first; ``#`` starts a comment; blank lines are skipped.

Example
-------
>>> import tempfile, pathlib
>>> path = pathlib.Path(tempfile.mkdtemp()) / "keys.csv"
>>> _ = path.write_text("x,y\\n0,0\\n1,2.5\\n3,1\\n")
>>> load_points(path)
array([[0. , 0. ],
       [1. , 2.5],
       [3. , 1. ]])
"""

from __future__ import annotations

import io
import math
import os
import tokenize
import warnings
from pathlib import Path

import numpy as np

from viewer.scene import MAX_POINTS_PER_CURVE
from viewer.scene.model import LimitError, limit, read_source

__all__ = ["POINTS_SUFFIXES", "is_points_file", "load_points"]

#: File name endings :func:`load_points` reads (compared case-insensitively).
POINTS_SUFFIXES = (".csv", ".tsv", ".txt", ".npy")


def is_points_file(path: str | os.PathLike[str]) -> bool:
    """Whether ``path`` names a points file (by its suffix) rather than a scene file.

    Examples
    --------
    >>> is_points_file("keys.CSV"), is_points_file("scene.json")
    (True, False)
    """
    return Path(path).suffix.lower() in POINTS_SUFFIXES


def load_points(path: str | os.PathLike[str]) -> np.ndarray:
    """Read key points from a ``.csv`` / ``.tsv`` / ``.txt`` text file or a ``.npy`` array.

    Parameters
    ----------
    path : str or os.PathLike
        The file; its suffix picks the reader.

    Returns
    -------
    numpy.ndarray, shape (n, dim), float64
        The points, dim 2 or 3, all finite, 1 <= n <= ``MAX_POINTS_PER_CURVE``.

    Raises
    ------
    ValueError
        Unreadable or malformed file; the message starts with the file name (and the line
        number for text files).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "keys.npy"
    >>> np.save(path, np.array([[0, 0, 0], [1, 2, 3]]))
    >>> load_points(path).dtype, load_points(path).shape
    (dtype('float64'), (2, 3))
    """
    name = os.fspath(path)
    suffix = Path(name).suffix.lower()
    if suffix not in POINTS_SUFFIXES:
        raise ValueError(
            f"{name}: unsupported points file; expected one of {', '.join(POINTS_SUFFIXES)}"
        )
    most = limit("points", MAX_POINTS_PER_CURVE)
    data = read_source(name, text=suffix != ".npy")
    if suffix == ".npy":
        return _read_npy(io.BytesIO(data), name, most)
    return _read_text(data, name, most)


def _over(name: str, count: int | None, most: int) -> LimitError:
    amount = f"{count} points is" if count is not None else f"more than {most} points is"
    return LimitError(f"{name}: {amount} more than the limit of {most}", "points")


def _read_npy(file: io.BytesIO, name: str, most: int) -> np.ndarray:
    try:
        version = np.lib.format.read_magic(file)
        header = (np.lib.format.read_array_header_1_0 if version == (1, 0)
                  else np.lib.format.read_array_header_2_0)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # a mangled header can make Python's parser warn
            shape, _, dtype = header(file)
        # NB: read_array allocates what the header announces before reading it: check the
        # announced size against the file (and the shape against the limit) first.
        if dtype.hasobject:
            raise ValueError("an array of Python objects")
        count = math.prod(shape)
        if count * dtype.itemsize > len(file.getbuffer()) - file.tell():
            raise ValueError(f"the file is shorter than its header's shape {shape}")
        if len(shape) == 2 and shape[0] > most:
            raise _over(name, shape[0], most)
        file.seek(0)
        array = np.lib.format.read_array(file, allow_pickle=False)
    except LimitError:
        raise
    except (ValueError, EOFError, SyntaxError, TypeError, OverflowError,
            tokenize.TokenError) as error:  # what numpy's header parser raises on garbage
        raise ValueError(f"{name}: not a valid .npy file ({' '.join(str(error).split())})"
                         ) from None
    if array.dtype.kind not in "iuf":
        raise ValueError(f"{name}: expected an array of real numbers, got dtype {array.dtype}")
    if array.ndim != 2 or array.shape[1] not in (2, 3) or array.shape[0] == 0:
        raise ValueError(f"{name}: expected shape (n, 2) or (n, 3), got {array.shape}")
    points = np.ascontiguousarray(array, dtype=np.float64)
    finite = np.isfinite(points)
    if not finite.all():
        row, column = np.argwhere(~finite)[0]
        raise ValueError(
            f"{name}: row {row}, column {column}: expected a finite number, "
            f"got {points[row, column]}"
        )
    return points


def _read_text(data: bytes, name: str, most: int) -> np.ndarray:
    try:
        text = data.decode("utf-8-sig")
    except UnicodeDecodeError as error:
        line = data.count(b"\n", 0, error.start) + 1
        raise ValueError(f"{name}:{line}: not valid UTF-8; save the file as UTF-8") from None
    nul = data.find(b"\0")
    if nul >= 0:
        line = data.count(b"\n", 0, nul) + 1
        raise ValueError(f"{name}:{line}: NUL byte: not a text file; save the points as text")
    lines = text.splitlines()
    # The first data line (not blank, not a comment) decides separator and header.
    first = next((i for i, line in enumerate(lines) if _content(line)), None)
    if first is None:
        raise ValueError(f"{name}: no points found")
    delimiter = _delimiter(_content(lines[first]))
    header = not _all_numbers(_split(_content(lines[first]), delimiter))
    start = first + 1 if header else first
    if not any(_content(line) for line in lines[start:]):  # stops at the first data line
        raise ValueError(f"{name}: no points found")
    # Bounded work: a file with more lines than the limit stops one row past it (blank and
    # comment lines are not rows, which numpy >= 1.23 warns about: that is what is meant).
    rows = {"max_rows": most + 1} if len(lines) - start > most else {}
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", "Input line", UserWarning)
            warnings.filterwarnings("ignore", "loadtxt: input contained no data", UserWarning)
            points = np.loadtxt(
                io.StringIO(text),
                delimiter=delimiter,
                comments="#",
                skiprows=start,
                ndmin=2,
                dtype=np.float64,
                **rows,
            )
    except ValueError as error:
        _raise_first_bad_line(lines, start, delimiter, name, error)
    if len(points) > most:
        raise _over(name, len(points) if len(lines) - start == len(points) else None, most)
    if points.shape[0] == 0:
        raise ValueError(f"{name}: no points found")
    if points.shape[1] not in (2, 3):
        line = _data_line_numbers(lines, start)[0]
        raise ValueError(f"{name}:{line}: expected 2 or 3 numbers a line, got {points.shape[1]}")
    finite = np.isfinite(points)
    if not finite.all():
        row, column = np.argwhere(~finite)[0]
        line = _data_line_numbers(lines, start)[row]
        raise ValueError(
            f"{name}:{line}: column {column + 1}: expected a finite number, "
            f"got {points[row, column]}"
        )
    return points


def _content(line: str) -> str:
    return line.split("#", 1)[0].strip()


def _delimiter(line: str) -> str | None:
    for candidate in (",", ";", "\t"):
        if candidate in line:
            return candidate
    return None  # whitespace


def _split(line: str, delimiter: str | None) -> list[str]:
    return [field.strip() for field in line.split(delimiter)]


def _all_numbers(fields: list[str]) -> bool:
    try:
        [float(field) for field in fields]
    except ValueError:
        return False
    return True


def _data_line_numbers(lines: list[str], start: int) -> list[int]:
    """1-based line numbers of the data lines after ``start`` (only on an error path)."""
    return [i + 1 for i in range(start, len(lines)) if _content(lines[i])]


def _raise_first_bad_line(
    lines: list[str], start: int, delimiter: str | None, name: str, error: ValueError
) -> None:
    """Walk the lines to name the first that ``np.loadtxt`` could not read."""
    shown = {None: "whitespace", "\t": "tabs"}.get(delimiter, f"'{delimiter}'")
    width = None
    for number in _data_line_numbers(lines, start):
        fields = _split(_content(lines[number - 1]), delimiter)
        width = width or len(fields)
        if len(fields) != width or width not in (2, 3):
            raise ValueError(
                f"{name}:{number}: expected {width if width in (2, 3) else '2 or 3'} numbers "
                f"separated by {shown}, got {lines[number - 1].strip()!r}"
            ) from None
        for column, field in enumerate(fields, 1):
            try:
                float(field)
            except ValueError:
                raise ValueError(
                    f"{name}:{number}: column {column}: expected a number, got {field!r}"
                ) from None
    raise ValueError(f"{name}: {error}") from None
