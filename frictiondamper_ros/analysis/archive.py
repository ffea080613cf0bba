"""Recordings of an archive: finding them under paths and globs, and the content-derived key of an analysis.

A *recording* is a rosbag2 bag directory (one holding ``metadata.yaml``) or a loose ``.mcap`` file (one not inside
a bag directory). :func:`find_recordings` takes what a user types (bag directories, ``.mcap`` files, folders to
search recursively, globs) and returns each recording once, in a stable order.

:func:`analysis_key` names one analysis by what determines its result: a hash of the recording's data files
(their names, sizes and every byte: not a file date, so a copy or a touched file keeps its key and an edited one
does not), the configuration's parameters, the options that change the result and the package's version.
"""

from __future__ import annotations

import glob
import hashlib
import json
import os
import re
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from pathlib import Path

from frictiondamper_ros import __version__
from frictiondamper_ros.errors import MissingPathError

#: Bumped when the result files change meaning or layout, so that older results are redone, not reused.
RESULTS_FORMAT = 1
_HASH_BLOCK = 1 << 20
_GLOB_CHARACTERS = re.compile(r"[*?\[]")
_UNSAFE_NAME = re.compile(r"[^A-Za-z0-9._-]+")


@dataclass(frozen=True)
class Recording:
    """One recording found in an archive.

    Attributes
    ----------
    path : Path
        The bag directory or ``.mcap`` file, absolute (workers of a cluster open it by this path).
    name : str
        How the user's arguments reach it (their spelling plus the part found below a searched folder): the
        ``recording`` column of the results.
    """

    path: Path
    name: str

    @property
    def identifier(self) -> str:
        """A file name unique to this recording's path: its readable stem and a hash of the absolute path."""
        stem = _UNSAFE_NAME.sub("_", self.path.name.removesuffix(".mcap")).strip("._") or "recording"
        return f"{stem[:64]}-{hashlib.blake2b(str(self.path).encode(), digest_size=8).hexdigest()}"

    def data_files(self) -> list[Path]:
        """The ``.mcap`` files holding the recording's messages, sorted (a bag directory's, or the file itself)."""
        return sorted(self.path.glob("*.mcap")) if self.path.is_dir() else [self.path]


def _is_bag_directory(path: Path) -> bool:
    return path.is_dir() and (path / "metadata.yaml").is_file()


def _search(folder: Path, name: str, exclude: Path | None) -> Iterable[tuple[Path, str]]:
    """Bag directories and loose ``.mcap`` files below ``folder`` (not descending into bags or ``exclude``)."""
    for root, directories, files in os.walk(folder, followlinks=False):
        here = Path(root)
        directories.sort()
        keep = []
        for directory in directories:
            child = here / directory
            if directory.startswith(".") or (exclude is not None and child.resolve() == exclude):
                continue
            if _is_bag_directory(child):
                yield child, str(Path(name) / child.relative_to(folder))
            else:
                keep.append(directory)
        directories[:] = keep
        for file in sorted(files):
            if file.endswith(".mcap") and not file.startswith("."):
                yield here / file, str(Path(name) / (here / file).relative_to(folder))


def find_recordings(arguments: Iterable[str | os.PathLike[str]], *, exclude: str | os.PathLike[str] | None = None
                    ) -> list[Recording]:
    """The recordings named by ``arguments``, each once, in argument order then sorted within a folder.

    Parameters
    ----------
    arguments : paths or glob patterns
        A bag directory (with ``metadata.yaml``) or an ``.mcap`` file is one recording; any other directory is
        searched recursively for both (without descending into a bag directory or a hidden folder); a pattern
        with ``*``, ``?`` or ``[`` that names no existing path is expanded (``**`` recursively) to the folders
        and ``.mcap`` files it matches.
    exclude : path, optional
        A folder never searched (the results directory, whose output bags are not recordings to analyse).

    Raises
    ------
    MissingPathError
        (a FileNotFoundError) Naming an argument that is no path and matches none.
    """
    excluded = Path(exclude).resolve() if exclude is not None else None
    found: dict[Path, Recording] = {}
    for argument in arguments:
        text = os.fspath(argument)
        if not Path(text).exists() and _GLOB_CHARACTERS.search(text):  # a pattern matches folders and .mcap files
            candidates = [match for match in sorted(glob.glob(text, recursive=True))
                          if Path(match).is_dir() or match.endswith(".mcap")]
        else:  # a named file is a recording whatever its suffix
            candidates = [text]
        if not candidates or not Path(candidates[0]).exists():
            raise MissingPathError(f"{text}: no such recording, folder or matching path")
        for candidate in candidates:
            path = Path(candidate)
            if _is_bag_directory(path) or path.is_file():
                entries: Iterable[tuple[Path, str]] = [(path, candidate)]
            else:
                entries = _search(path, candidate, excluded)
            for entry, name in entries:
                resolved = entry.resolve()
                found.setdefault(resolved, Recording(resolved, name))
    return list(found.values())


def data_digest(recording: Recording) -> str:
    """BLAKE2b-128 of the recording's data files: for each (sorted) its name, its size and all its bytes."""
    digest = hashlib.blake2b(digest_size=16)
    for file in recording.data_files():
        digest.update(f"{file.name}\0{file.stat().st_size}\0".encode())
        with open(file, "rb") as handle:
            while block := handle.read(_HASH_BLOCK):
                digest.update(block)
    return digest.hexdigest()


def analysis_key(data: str, parameters: Mapping[str, object], options: Mapping[str, object]) -> str:
    """The content-derived key of one analysis: a hash of the data digest (:func:`data_digest`), the
    configuration's ``parameters`` (:meth:`MonitorConfig.to_parameters`), the result-changing ``options`` (topic,
    recover), the package version and :data:`RESULTS_FORMAT`."""
    document = json.dumps({"data": data, "parameters": dict(parameters), "options": dict(options),
                           "version": __version__, "format": RESULTS_FORMAT}, sort_keys=True, default=str)
    return hashlib.blake2b(document.encode(), digest_size=16).hexdigest()
