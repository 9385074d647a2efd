"""Atomic file output: a result file is either complete or absent, never half-written."""

from __future__ import annotations

import csv
import errno
import json
import os
import re
import tempfile
from collections.abc import Callable, Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any


def atomic_write(path: str | os.PathLike, write: Callable[[Path], None]) -> Path:
    """Call ``write(tmp_path)`` on a temporary file beside ``path``, flush it to disk, then
    rename it into place (and flush the rename): complete or absent after a kill or a power
    loss."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=path.suffix)
    os.close(fd)
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # mkstemp's 0600 would make results private
    try:
        write(Path(tmp))
        _sync_file(tmp)
        os.replace(tmp, path)
        _sync_folder(path.parent)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def _sync_file(path: str | os.PathLike) -> None:
    """fsync a file (opened for writing: Windows' flush needs write access)."""
    fd = os.open(path, os.O_RDWR)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _sync_folder(path: str | os.PathLike) -> None:
    """fsync a folder's entries (a rename in it). Windows cannot open a folder, and some
    filesystems (network, FUSE) cannot sync one: both skip it. macOS's fsync is not a full
    flush to the platter (F_FULLFSYNC), so there the rename survives a kill, not every power
    loss."""
    if os.name == "nt":
        return
    fd = os.open(path, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
    try:
        os.fsync(fd)
    except OSError as error:
        if error.errno not in (errno.EINVAL, errno.ENOTSUP, errno.ENOSYS, errno.EBADF):
            raise
    finally:
        os.close(fd)


# what atomic_write's mkstemp names a temporary file: ".<name>.<8 of [a-z0-9_]><name's suffix>"
_PARTIAL = re.compile(r"^\.(?P<name>.+)\.[a-z0-9_]{8}(?P<suffix>\.[^.]*)?$")


def remove_partial_writes(directory: str | os.PathLike) -> list[Path]:
    """Delete the temporary files a killed :func:`atomic_write` left in ``directory`` (not its
    subfolders); every other file stays. Call it where one process owns the directory (a run
    starting or resuming). Returns the removed paths."""
    removed = []
    for path in sorted(Path(directory).glob(".*")):
        match = _PARTIAL.match(path.name)
        if match and path.is_file() and (match["suffix"] or "") == Path(match["name"]).suffix:
            path.unlink()
            removed.append(path)
    return removed


def write_text(path: str | os.PathLike, text: str) -> Path:
    return atomic_write(path, lambda tmp: tmp.write_text(text))


def write_json(path: str | os.PathLike, data: Any) -> Path:
    return write_text(path, json.dumps(data, indent=2, sort_keys=False, default=str) + "\n")


def write_csv(
    path: str | os.PathLike, rows: Iterable[Mapping[str, Any]], fieldnames: Sequence[str]
) -> Path:
    def write(tmp: Path) -> None:
        with tmp.open("w", newline="") as handle:
            writer = csv.DictWriter(handle, fieldnames=list(fieldnames))
            writer.writeheader()
            writer.writerows(rows)

    return atomic_write(path, write)


def save_figure(path: str | os.PathLike, figure: Any, **savefig_kwargs: Any) -> Path:
    """Save a matplotlib figure atomically (format from the suffix of ``path``)."""
    fmt = Path(path).suffix.lstrip(".") or "png"
    return atomic_write(path, lambda tmp: figure.savefig(tmp, format=fmt, **savefig_kwargs))


def not_npy_message(path: str | Path) -> str | None:
    """What the file at ``path`` is when it is not a ``.npy`` array, and how to make one (None
    when it starts as a ``.npy`` file does): an ``.npz`` archive, a text table (CSV), or other
    bytes."""
    head = Path(path).read_bytes()[:512]
    if head.startswith(b"\x93NUMPY"):
        return None
    if head.startswith(b"PK"):
        return (
            f"{path} is a zip archive (an .npz?), not a .npy array; save the one array: "
            "np.save('demo.npy', np.load(PATH)['NAME'])"
        )
    try:
        text = head.decode("utf-8")
    except UnicodeDecodeError:
        return f"{path} is not a .npy array (its first bytes are {head[:8]!r})"
    sep = "," if "," in text else None
    how = "delimiter=','" if sep else ""
    return (
        f"{path} is a text file ({'CSV' if sep else 'text'}), not a .npy array; convert it "
        f"once: np.save('demo.npy', np.loadtxt(PATH{', ' + how if how else ''}))"
    )


def read_csv_rows(path: str | Path) -> list[dict[str, str]]:
    """The rows of the CSV file at ``path`` as dicts of strings keyed by its header."""
    with Path(path).open(newline="") as handle:
        return list(csv.DictReader(handle))
