"""Output paths of the commands, checked before any work starts.

A command that would compute for minutes and then fail to write its result
checks where it writes first: each helper tries the path for real (creates
the folder, opens the file) and raises [`InvalidInput`][redik.errors.InvalidInput]
naming the option, the path and the reason.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

from .errors import InvalidInput


def output_folder(path: str | os.PathLike[str], option: str) -> Path:
    """A folder that files can be written into, created (with its parents) if missing.

    An empty path is refused: ``Path("")`` is the working directory, which nobody names that way.
    """
    if isinstance(path, str) and not path.strip():
        raise InvalidInput(
            f"{option} {path!r} is empty: name a folder to write into (such as {option} paper; "
            "'.' is the working directory)"
        )
    folder = Path(path)
    if folder.exists() and not folder.is_dir():
        raise InvalidInput(f"{option} {folder}: this is a file, not a folder; name a folder to write into")
    try:
        folder.mkdir(parents=True, exist_ok=True)
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as exc:
        raise InvalidInput(
            f"{option} {folder}: cannot write into this folder ({exc.strerror or exc})"
        ) from exc
    return folder


def output_file(path: str | os.PathLike[str], option: str) -> Path:
    """A file path that can be written, in a folder that exists; an existing file is left as it is."""
    file = Path(path)
    if file.is_dir():
        raise InvalidInput(f"{option} {file}: this is a folder; name a file to write")
    if not file.parent.is_dir():
        raise InvalidInput(f"{option} {file}: the folder {file.parent} does not exist")
    existed = file.exists()
    try:
        with file.open("a"):
            pass
    except OSError as exc:
        raise InvalidInput(f"{option} {file}: cannot write this file ({exc.strerror or exc})") from exc
    if not existed:
        file.unlink()
    return file
