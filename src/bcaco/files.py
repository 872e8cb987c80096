"""The files a command reads and writes, checked before any work starts: one :class:`InputError` line
that names the file and what is wrong with it.

* :func:`check_output_file` / :func:`check_output_folder`: the folder exists, the path is no directory
  (or, for a folder, no file), and it can really be written — probed by opening it (an existing file,
  for appending, without changing it) or by creating and removing a file in its folder, so a read-only
  folder or file system, a missing permission or a full quota is found here and not after a long run.
  An output written as a stream may be a character device (``/dev/null``) or a pipe with a reader
  (``--json >(jq .)``); a pipe without a reader (writing would wait), a block device or a socket is
  refused, and so is every special file for an output that is written beside and moved into place.
* :func:`check_input_file`: a FIFO, device or socket given as an input is refused at once (reading a
  FIFO waits for a writer, a device never ends).
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

from .errors import InputError

_SPECIAL = (
    (stat.S_ISFIFO, "a FIFO (named pipe)"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


def special_kind(path: str | os.PathLike) -> str | None:
    """What kind of special file ``path`` is (``"a FIFO (named pipe)"``, ...), or None for a regular file,
    a directory, a link to one of those, or nothing there."""
    try:
        mode = os.stat(path).st_mode
    except OSError:
        return None
    for test, kind in _SPECIAL:
        if test(mode):
            return kind
    return None


def check_input_file(path: str | os.PathLike, what: str) -> None:
    """Raise :class:`InputError` if ``path`` is a special file (FIFO, device, socket)."""
    kind = special_kind(path)
    if kind is not None:
        raise InputError(f"{what} {path} is {kind}, not a file: give a regular file")


def _reason(err: OSError) -> str:
    return err.strerror or type(err).__name__


def _create_and_remove(path: Path) -> None:
    """Create ``path`` (which must not exist) and remove it again: :class:`OSError` where it cannot be."""
    os.close(os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o666))
    os.unlink(path)


def _check_stream_target(p: Path, what: str, kind: str) -> None:
    """A special file ``p`` as a streamed output: a character device that opens for writing, or a pipe
    with a reader; else :class:`InputError`."""
    if kind not in ("a character device", "a FIFO (named pipe)"):
        raise InputError(f"{what} file {p} is {kind}, not a regular file")
    try:
        os.close(os.open(p, os.O_WRONLY | os.O_NONBLOCK))
    except OSError as err:
        if kind.startswith("a FIFO"):
            raise InputError(f"{what} file {p} is {kind} with no reader, not a regular file") from None
        raise InputError(f"{what} file {p}: cannot be written ({_reason(err)})") from None


def check_output_file(path: str | os.PathLike, what: str, stream: bool = True) -> Path:
    """``path`` as a :class:`Path` once it is known to be writable as a file (see the module's text);
    else :class:`InputError` ``"{what} file {path}: ..."``. ``stream=False``: the output is written beside
    and moved into place, so no special file may stand there."""
    p = Path(path)
    parent = p.parent if str(p.parent) else Path(".")
    if not parent.is_dir():
        raise InputError(f"{what} file {p}: directory {parent} does not exist")
    if p.is_dir():
        raise InputError(f"{what} file {p} is a directory")
    kind = special_kind(p)
    if kind is not None:
        if not stream:
            raise InputError(f"{what} file {p} is {kind}, not a regular file")
        _check_stream_target(p, what, kind)
        return p
    try:
        if p.exists():
            os.close(os.open(p, os.O_WRONLY | os.O_APPEND))
        else:
            _create_and_remove(p)
    except OSError as err:
        raise InputError(f"{what} file {p}: cannot be written ({_reason(err)})") from None
    return p


def check_output_folder(path: str | os.PathLike, what: str) -> Path:
    """``path`` as a :class:`Path` once files can be written in it: an existing folder, or one whose
    parent exists (it is then created when written); else :class:`InputError` ``"{what} {path}: ..."``."""
    p = Path(path)
    if p.exists() and not p.is_dir():
        raise InputError(f"{what} {p} exists and is not a folder")
    where = p if p.is_dir() else (p.parent if str(p.parent) else Path("."))
    if not where.is_dir():
        raise InputError(f"{what} {p}: directory {where} does not exist")
    probe = where / f".bcaco-write-check-{os.getpid()}"
    try:
        _create_and_remove(probe)
    except OSError as err:
        raise InputError(f"{what} {p}: cannot write in {where} ({_reason(err)})") from None
    return p
