"""Where the commands write: checks of an output file or folder before anything is computed.

The rules (the README's "Limits and outputs" repeats them):

* An output the user *named as output* may be overwritten: ``--out fig.png`` replaces an existing
  ``fig.png``, and ``--plot DIR`` / ``plan --out DIR`` / ``bench --out DIR`` replace grasp-opt's own
  files in ``DIR``. Nothing else is ever written over.
* A file the same command reads (a scenario) is never an output: ``regions s.toml --out s.toml``,
  or ``plan DIR/plan.json --out DIR``, is refused (compared after resolving symlinks, and by
  inode where both exist).
* An empty path (``--out ""``) is refused, never read as "no output" or as the current folder.
* A file name must end in an extension of the format written (the figures are PNG: ``.png``;
  ``--out fig.jpg`` is refused with the supported list, never PNG bytes under another name).
* An existing target that is a folder, or not a regular file (``/dev/null``, a FIFO, a device), is
  refused: to write no figure, leave the flag out.
* An output folder is created when missing (with its parents); one that exists as a file, cannot be
  created, or is not writable (probed by creating and removing a file in it) is refused before any
  work is done.

Every refusal is a :class:`~grasp_opt.errors.ValidationError` naming the flag and the fix; the CLI
prints it as one line and exits 2.
"""

from __future__ import annotations

import os
import stat
import tempfile
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

from .errors import ValidationError

#: Extensions of the figures grasp-opt writes (matplotlib's Agg canvas, PNG).
FIGURE_SUFFIXES: tuple[str, ...] = (".png",)


def _path(value: Any, flag: str, what: str, optional: bool = True) -> Path:
    if isinstance(value, Path):
        text = str(value)
    elif isinstance(value, str):
        text = value
    elif isinstance(value, os.PathLike):
        text = os.fspath(value)
        text = text.decode() if isinstance(text, bytes) else text
    else:
        raise ValidationError(flag, f"is {value!r} ({type(value).__name__}), not a path", f"give {what}")
    if not text.strip():
        raise ValidationError(flag, "is empty", f"give {what}" + (f", or leave {flag} out to write nothing" if optional else ""))
    if "\0" in text:
        raise ValidationError(flag, "holds a NUL character", f"give {what}")
    return Path(text)


def _same(a: Path, b: Path) -> bool:
    """``a`` and ``b`` name the same file (by inode when both exist, else by resolved path)."""
    try:
        if a.exists() and b.exists():
            return os.path.samefile(a, b)
        return a.resolve() == b.resolve()
    except OSError:
        return False


def _check_inputs(path: Path, flag: str, inputs: Iterable[str | os.PathLike[str]], fix: str) -> None:
    for given in inputs:
        if _same(path, Path(given)):
            raise ValidationError(flag, f"{str(path)!r} is also an input of this command ({os.fspath(given)})",
                                  f"writing there would replace it; {fix}")


def _check_target(path: Path, flag: str, inputs: Iterable[str | os.PathLike[str]], fix: str) -> None:
    _check_inputs(path, flag, inputs, fix)
    try:
        info = path.stat()
    except (FileNotFoundError, NotADirectoryError):  # a new file (a parent that is a file: the folder check says so)
        return
    except OSError as exc:
        raise ValidationError(flag, f"{str(path)!r} cannot be examined ({exc.strerror or exc})", fix) from None
    if stat.S_ISDIR(info.st_mode):
        raise ValidationError(flag, f"{str(path)!r} is a folder, where a file is written", fix)
    if not stat.S_ISREG(info.st_mode):
        raise ValidationError(flag, f"{str(path)!r} is not a regular file (a device, FIFO or socket)",
                              f"{fix}; to write nothing, leave {flag} out")


def _writable_folder(folder: Path, flag: str) -> None:
    """Create ``folder`` (and its parents) if missing and probe that a file can be written in it."""
    if folder.exists() and not folder.is_dir():
        raise ValidationError(flag, f"{str(folder)!r} exists and is not a folder", "give a folder (or a new name)")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        fd, probe = tempfile.mkstemp(prefix=".grasp-opt-write-test-", dir=folder)
        os.close(fd)
        os.unlink(probe)
    except OSError as exc:
        raise ValidationError(flag, f"the folder {str(folder)!r} cannot be written ({exc.strerror or exc})",
                              "give a folder you can write to, or fix its permissions") from None


def output_file(path: Any, flag: str, *, inputs: Iterable[str | os.PathLike[str]] = (),
                suffixes: Sequence[str] = FIGURE_SUFFIXES, kind: str = "PNG") -> Path:
    """Check (and prepare: its folder is created) the output file ``path`` given for ``flag``
    (``"--out"``), by the module's rules; returns it as a Path. ``inputs``: the files the command
    reads. ``suffixes``: the extensions of the format written (``kind``)."""
    target = _path(path, flag, f"a file name ending in {' or '.join(suffixes)}")
    inputs = list(inputs)
    _check_inputs(target, flag, inputs, "give another file name")
    if target.suffix.lower() not in suffixes:
        ext = f"the extension {target.suffix!r}" if target.suffix else "no extension"
        raise ValidationError(flag, f"{str(target)!r} has {ext}, but the figure is written as {kind}",
                              f"give a name ending in {', '.join(suffixes)} (the supported extensions)")
    _check_target(target, flag, inputs, "give another file name")
    _writable_folder(target.parent, flag)
    return target


def output_folder(path: Any, flag: str, *, inputs: Iterable[str | os.PathLike[str]] = (),
                  files: Iterable[str] = (), optional: bool = True) -> Path:
    """Check (and create) the output folder ``path`` given for ``flag``; ``files``: the names the
    command writes into it, each checked as :func:`output_file`'s target (never an input, a folder
    or a special file); ``optional``: the flag may be left out (said in the empty-path error).
    Returns the folder as a Path."""
    folder = _path(path, flag, "a folder name", optional)
    inputs = list(inputs)
    for given in inputs:
        if _same(folder, Path(given)):
            raise ValidationError(flag, f"{str(folder)!r} is also an input of this command", "give another folder")
    for name in files:
        _check_target(folder / name, flag, inputs, "give another folder")
    _writable_folder(folder, flag)
    return folder


def figure_names(inputs: Sequence[str | os.PathLike[str]], suffix: str = ".png") -> list[tuple[str, str | None]]:
    """One figure file name per input, ``STEM.png``, unique within the run: a later input whose
    stem is taken (``a/x.toml`` then ``b/x.toml``) gets ``STEM-2.png``, ``STEM-3.png``, ... (names
    compared case-insensitively, so they stay distinct on any file system). Returns ``(name,
    note)`` pairs; ``note`` says why a name was changed (None when it was not)."""
    used: dict[str, str] = {}
    out: list[tuple[str, str | None]] = []
    for given in inputs:
        stem = Path(given).stem or "figure"
        name, k = f"{stem}{suffix}", 1
        while name.lower() in used:
            k += 1
            name = f"{stem}-{k}{suffix}"
        note = None if k == 1 else f"{stem}{suffix} is the figure of {used[f'{stem}{suffix}'.lower()]}, so this one is {name}"
        used[name.lower()] = os.fspath(given)
        out.append((name, note))
    return out


__all__ = ["FIGURE_SUFFIXES", "figure_names", "output_file", "output_folder"]
