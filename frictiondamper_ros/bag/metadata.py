"""A bag's metadata: its ``metadata.yaml`` (the ``rosbag2_bagfile_information`` mapping, its version checked), the
``.mcap`` files it lists (or those of the directory without it), and the ``rosbag2`` metadata record of a single
``.mcap`` file. Every problem is said here, once, as a warning, or raised as :class:`BagError`."""

from __future__ import annotations

import logging
import re
from pathlib import Path
from typing import Any

import yaml
from mcap.reader import SeekingReader

from frictiondamper_ros.bag import yaml_text
from frictiondamper_ros.bag.errors import RECORD_ERRORS, BagError, MissingBagError, error_message
from frictiondamper_ros.bag.mcap_file import open_mcap
from frictiondamper_ros.bag.storage_format import METADATA_VERSION

__all__ = ["bag_files", "mcap_custom_data"]

_LOG = logging.getLogger(__name__)
_FILE_NUMBER = re.compile(r"^(.*)_(\d+)$")


def _file_order(path: Path) -> tuple[str, int, str]:
    """Sort key of a bag's ``.mcap`` files: a split bag's ``NAME_2`` before ``NAME_10``, as rosbag2 numbers them."""
    match = _FILE_NUMBER.match(path.stem)
    return (match[1], int(match[2]), path.name) if match else (path.stem, -1, path.name)


def _read_metadata(metadata_path: Path) -> dict[str, Any] | None:
    """The ``rosbag2_bagfile_information`` mapping of a metadata.yaml (None, with a warning, when unreadable)."""
    try:
        loaded = yaml_text.load(metadata_path.read_text(encoding="utf-8"))
    except (yaml.YAMLError, OSError, UnicodeDecodeError) as error:
        _LOG.warning("%s: unreadable (%s); using the .mcap files in the directory", metadata_path, error)
        return None
    metadata = loaded.get("rosbag2_bagfile_information") if isinstance(loaded, dict) else None
    if not isinstance(metadata, dict):
        _LOG.warning("%s: no rosbag2_bagfile_information; using the .mcap files in the directory", metadata_path)
        return None
    return metadata


def _check_version(metadata_path: Path, version: object) -> None:
    if not isinstance(version, int) or isinstance(version, bool) or not 1 <= version <= METADATA_VERSION:
        _LOG.warning("%s: version %s is not one this reader knows (1 to %d); read as version %d", metadata_path,
                     version, METADATA_VERSION, METADATA_VERSION)


def bag_files(path: Path) -> tuple[list[Path], Any]:
    """The bag's ``.mcap`` files, and its metadata mapping (None when missing or unreadable, which is said here,
    once)."""
    if path.is_file():
        return [path], None
    if not path.is_dir():
        raise MissingBagError(f"{path}: no such bag (neither a directory nor an .mcap file)")
    metadata_path = path / "metadata.yaml"
    listed = None
    metadata: Any = None
    if metadata_path.is_file():
        metadata = _read_metadata(metadata_path)
        if metadata is not None:
            _check_version(metadata_path, metadata.get("version"))
            if metadata.get("relative_file_paths"):
                listed = (str(metadata.get("storage_identifier", "mcap")),
                          [str(name) for name in metadata["relative_file_paths"]])
    files: list[Path] = []
    if listed is not None:
        storage, names = listed
        if storage != "mcap":
            raise BagError(f"{path}: storage {storage!r} is not mcap")
        files = [path / name for name in names]
        missing = [str(file) for file in files if not file.is_file()]
        if missing:
            raise BagError(f"{path}: metadata.yaml lists missing file(s) {', '.join(missing)}")
    else:
        files = sorted(path.glob("*.mcap"), key=_file_order)
        if files and not metadata_path.exists():
            _LOG.warning("%s: no metadata.yaml; reading the .mcap files in the directory (%s)", path,
                         ", ".join(file.name for file in files))
    if not files:
        raise BagError(f"{path}: no .mcap file in the bag directory")
    return files, metadata


def mcap_custom_data(path: Path, size: int) -> Any:
    """The ``custom_data`` of a file's ``rosbag2`` metadata record, read through its summary (None without one;
    a warning when it is unreadable)."""
    stream, _ = open_mcap(path)
    with stream:
        stream.seek(0)
        try:
            for record in SeekingReader(stream, record_size_limit=max(size, 1)).iter_metadata():
                if record.name == "rosbag2":
                    return (yaml_text.load(record.metadata.get("serialized_metadata", "")) or {}).get(
                        "custom_data")
        except (*RECORD_ERRORS, yaml.YAMLError, AttributeError) as error:
            _LOG.warning("%s: unreadable rosbag2 metadata record (%s)", path, error_message(error))
    return None
