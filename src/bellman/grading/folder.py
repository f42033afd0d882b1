"""A read-only copy of a submission folder: regular files and folders only, size capped.

The grader never reads or runs a submission where it was handed in: :func:`copy_folder`
copies it first, refusing symbolic links, hard links and special files (devices, FIFOs,
sockets) without opening them, stopping at a total size, a number of files and a depth, and
leaves the copy read-only (files 0444, folders 0555). ``answers.json`` and ``policy.py`` are
copied first, so that a folder too large still has them.
"""

from __future__ import annotations

import os
import stat
from dataclasses import dataclass, field
from pathlib import Path

#: Copied first, in this order.
FIRST = ("answers.json", "policy.py")
SKIPPED = ("__pycache__", ".git")
CHUNK = 1 << 20


@dataclass
class Copy:
    """What :func:`copy_folder` did."""

    folder: Path
    refused: list[str] = field(default_factory=list)
    """One line per entry not copied, naming it and why (``link.txt is a symbolic link``)."""
    incomplete: str | None = None
    """Why the copy stopped early (a limit reached), or ``None``."""


def _kind(mode: int) -> str:
    if stat.S_ISLNK(mode):
        return "a symbolic link"
    if stat.S_ISFIFO(mode):
        return "a FIFO"
    if stat.S_ISSOCK(mode):
        return "a socket"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    return "a special file"


def copy_folder(
    src: Path,
    dst: Path,
    max_bytes: int,
    max_files: int = 1000,
    max_depth: int = 8,
) -> Copy:
    """Copy ``src`` to ``dst`` (which must not exist) as this module says; never raises.

    Parameters
    ----------
    src, dst
        The submission and where its copy goes.
    max_bytes
        Largest total size of the copied files; the copy stops before the file that would
        pass it.
    max_files, max_depth
        Most files, and deepest nesting of folders, copied.
    """
    result = Copy(Path(dst))
    budget = {"bytes": max_bytes, "files": max_files}
    dirs: list[Path] = []

    def copy_file(source: str, target: Path, rel: str) -> None:
        try:
            fd = os.open(source, os.O_RDONLY | os.O_NOFOLLOW | os.O_NONBLOCK)
        except OSError as exc:
            result.refused.append(f"{rel} could not be read ({exc.strerror})")
            return
        try:
            st = os.fstat(fd)
            if not stat.S_ISREG(st.st_mode):  # replaced since it was listed
                result.refused.append(f"{rel} is {_kind(st.st_mode)}: not copied")
                return
            if st.st_nlink > 1:
                result.refused.append(f"{rel} is a hard link to another file: not copied")
                return
            if budget["files"] <= 0:
                result.incomplete = f"it holds more than {max_files} files"
                return
            written = 0
            out = os.open(target, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
            try:
                while chunk := os.read(fd, CHUNK):
                    written += len(chunk)
                    if written > budget["bytes"]:
                        break
                    os.write(out, chunk)
            finally:
                os.close(out)
            if written > budget["bytes"]:
                os.unlink(target)
                result.incomplete = f"its files hold more than {max_bytes / 2**20:g} MB"
                return
            os.chmod(target, 0o444)
            budget["bytes"] -= written
            budget["files"] -= 1
        finally:
            os.close(fd)

    def walk(source: Path, target: Path, rel: str, depth: int) -> None:
        os.mkdir(target, 0o700)
        dirs.append(target)
        try:
            entries = {e.name: e for e in os.scandir(source)}
        except OSError as exc:
            result.refused.append(f"{rel or 'the folder'} could not be listed ({exc.strerror})")
            return
        order = [n for n in FIRST if n in entries and depth == 0]
        order += sorted(n for n in entries if n not in order)
        for name in order:
            if result.incomplete:
                return
            entry, path = entries[name], f"{rel}{name}"
            try:
                mode = entry.stat(follow_symlinks=False).st_mode
            except OSError:
                continue
            if stat.S_ISDIR(mode):
                if name in SKIPPED:
                    continue
                if depth + 1 > max_depth:
                    result.refused.append(f"{path}/ is nested deeper than {max_depth} folders")
                    continue
                walk(Path(entry.path), target / name, f"{path}/", depth + 1)
            elif stat.S_ISREG(mode):
                copy_file(entry.path, target / name, path)
            else:
                result.refused.append(f"{path} is {_kind(mode)}: not copied")

    try:
        walk(Path(src), Path(dst), "", 0)
    except OSError as exc:
        result.incomplete = f"it could not be copied ({exc.strerror})"
    for d in reversed(dirs):
        os.chmod(d, 0o555)
    return result
