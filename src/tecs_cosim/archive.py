"""Zip archives (SSP packages, FMUs) read without trusting their entry names.

CPython's `zipfile.extractall` writes nothing outside its folder: it drops `..` components, a
leading slash and a drive letter, and writes a symbolic link entry as a plain file holding the
link's target. But it does so silently (`../x` lands as `x`), and fmpy's `extract` checks only
backslashes, colons and a leading slash before calling it. Here every entry is checked before
anything is extracted, and an archive with one bad entry is refused as a whole, naming the entry.
"""

from __future__ import annotations

import stat
import zipfile
import zlib
from pathlib import Path

# What reading a damaged or unusual archive raises: a bad CRC or header, a truncated or corrupt
# deflate stream, an encrypted entry (RuntimeError), an unsupported compression method.
READ_ERRORS = (zipfile.BadZipFile, zlib.error, EOFError, RuntimeError, NotImplementedError, ValueError)


class UnsafeArchive(ValueError):
    """An archive with an entry that could be written outside the extraction folder, or cannot be
    extracted; the message names the archive and the entry."""


def refusal(info: zipfile.ZipInfo) -> str | None:
    """Why an entry must not be extracted, or None if it is a plain relative file or folder."""
    name = info.filename
    if not name:
        return "it has an empty name"
    if "\x00" in name:
        return "its name contains a NUL character"
    if "\\" in name:
        return "its name contains a backslash (zip entry names use '/')"
    if name.startswith("/"):
        return "it is an absolute path"
    if ":" in name:
        return "its name contains ':' (a drive letter or a device)"
    if ".." in name.rstrip("/").split("/"):
        return "its path has a '..' component"
    mode = info.external_attr >> 16
    if stat.S_IFMT(mode) and not (stat.S_ISREG(mode) or stat.S_ISDIR(mode)):
        return "it is a symbolic link" if stat.S_ISLNK(mode) else "it is not a regular file or folder"
    return None


def checked_names(archive: zipfile.ZipFile, label: str) -> set[str]:
    """The entry names of an open archive, each one checked; UnsafeArchive names the first bad one."""
    for info in archive.infolist():
        reason = refusal(info)
        if reason:
            raise UnsafeArchive(f"{label}: entry {info.filename!r} is refused: {reason}; nothing was extracted")
    return set(archive.namelist())


def extract(path: Path, folder: Path, label: str) -> set[str]:
    """Extract an archive into `folder` (created) after checking every entry; return the names.

    Raises UnsafeArchive for a refused entry (nothing is written then) or an archive that cannot be
    read or extracted, zipfile.BadZipFile if `path` is not a zip archive at all.
    """
    with zipfile.ZipFile(path) as archive:
        names = checked_names(archive, label)
        folder.mkdir(parents=True, exist_ok=True)
        root = folder.resolve()
        for info in archive.infolist():  # the checks above already exclude this; kept as a second guard
            target = (root / info.filename).resolve()
            if target != root and root not in target.parents:
                raise UnsafeArchive(f"{label}: entry {info.filename!r} would be written outside its folder")
        for info in archive.infolist():
            try:
                archive.extract(info, folder)
            except (*READ_ERRORS, OSError) as error:
                raise UnsafeArchive(f"{label}: cannot extract entry {info.filename!r}: {error}") from error
    return names
