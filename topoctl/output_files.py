"""Output files of the commands: checked before the work, moved into place all together.

A comparison or a study runs for minutes and writes its files at the end, so the folder is
checked first (:func:`unwritable_folder`, which creates nothing) and the files are written
beside their final names and then moved onto them together (:func:`move_into_place`): a
failure leaves the previous run's files as they were, never a mix of two runs.

Examples
--------
>>> import tempfile
>>> with tempfile.TemporaryDirectory() as tmp:
...     final = Path(tmp) / "out.txt"
...     with staged([final]) as (tmp_path,):
...         _ = tmp_path.write_text("new")
...     print(final.read_text(), sorted(p.name for p in Path(tmp).iterdir()))
new ['out.txt']
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from pathlib import Path

__all__ = ["move_into_place", "staged", "temporary_twin", "unwritable_file", "unwritable_folder"]


def unwritable_folder(folder: Path) -> str | None:
    """Why files could not be written into ``folder``, or None when they can.

    A temporary file is written (and removed) in the folder, or in its nearest existing
    ancestor when the folder is still to be made; nothing is created, so a refused run
    leaves no empty folders behind. A dangling link counts as there (``mkdir`` would fail
    on it).

    >>> import tempfile
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     (Path(tmp) / "taken").touch()
    ...     fine = unwritable_folder(Path(tmp) / "new" / "deeper")
    ...     refused = unwritable_folder(Path(tmp) / "taken" / "sub")
    >>> fine is None, refused.endswith("is not a folder")
    (True, True)
    """
    existing = folder
    while not os.path.lexists(existing) and existing != existing.parent:
        existing = existing.parent
    if not existing.is_dir():
        what = "a broken link" if existing.is_symlink() else "not a folder"
        return f"cannot write into {folder}: {existing} is {what}"
    try:
        with tempfile.NamedTemporaryFile(dir=existing):
            pass
    except OSError as exc:
        return f"cannot write into {folder}: {exc.strerror or exc}"
    return None


def unwritable_file(path: Path) -> str | None:
    """Why ``path`` could not be written as a file, or None when it can (nothing created).

    >>> unwritable_file(Path("/")), unwritable_file(Path("/dev/null/out.json")) is not None
    ('cannot write /: it is a folder', True)
    """
    if path.is_dir():
        return f"cannot write {path}: it is a folder"
    if path.is_symlink() and not path.resolve().parent.is_dir():
        return f"cannot write {path}: it links to {path.resolve()}, in no folder"
    if path.exists():  # written in place: the file itself must take writes
        try:
            with path.open("ab"):  # appends nothing: the file is left as it was
                pass
        except OSError as exc:
            return f"cannot write {path}: {exc.strerror or exc}"
        return None
    return unwritable_folder(path.parent)


def temporary_twin(path: Path, tag: str = "tmp") -> Path:
    """A hidden name beside ``path`` for this process: ``.NAME.PID.TAG``."""
    return path.with_name(f".{path.name}.{os.getpid()}.{tag}")


def move_into_place(moves: Sequence[tuple[Path, Path]]) -> None:
    """Move each ``(temporary, final)`` file onto its final path: all of them, or none.

    The files already at the final paths are set aside until every move has succeeded;
    if one fails, the moved ones are taken back and those set aside restored, and the
    error is raised. The temporary files are gone afterwards either way.
    """
    aside: list[tuple[Path, Path]] = []
    moved: list[Path] = []
    try:
        for temporary, final in moves:
            if os.path.lexists(final):
                old = temporary_twin(final, "old")
                os.replace(final, old)
                aside.append((final, old))
            os.replace(temporary, final)
            moved.append(final)
    except OSError:
        for final in moved:
            final.unlink(missing_ok=True)
        for final, old in aside:
            os.replace(old, final)
        raise
    finally:
        for _, old in aside:
            old.unlink(missing_ok=True)
        for temporary, _ in moves:
            temporary.unlink(missing_ok=True)


@contextmanager
def staged(finals: Sequence[Path]) -> Iterator[list[Path]]:
    """Temporary paths to write ``finals`` to, moved into place together on success.

    When the block raises, the temporary files are removed and ``finals`` stay as they were.
    """
    temporaries = [temporary_twin(path) for path in finals]
    try:
        yield temporaries
    except BaseException:
        for path in temporaries:
            path.unlink(missing_ok=True)
        raise
    move_into_place(list(zip(temporaries, finals, strict=True)))
