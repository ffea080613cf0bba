"""``frictiondamper info BAG``: what a recording holds, like ``ros2 bag info``, for any MCAP file.

For a bag directory or a single ``.mcap`` file, whatever its profile and encodings: the files (size, profile,
chunk compression, how they are read), duration, start and end, message count, and per topic its type, count,
serialization format and offered QoS. ``--json`` prints the same as one JSON object (``topics: [{name, type,
count, ...}]``, ``message_count``, ``start_time_ns``, ``end_time_ns``, ``files``, ``damage``, ``salvage``).
A damaged file is an error (exit 1) unless ``--recover``: then its damage and what is salvaged are listed.
``--verify`` also reads every chunk and checks its CRC (a complete file is otherwise read through its summary).

Example
-------
frictiondamper info bags/curve_squeal --json
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
from typing import Any


def add_parser(subparsers: argparse._SubParsersAction) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "info",
        help="show what a bag holds: files, duration, topics with type, count and QoS (like ros2 bag info)",
        description="Print the files, size, compression, duration, start and end, message count and per-topic "
        "type, count, serialization format and offered QoS of a bag directory or a single .mcap file.",
    )
    parser.add_argument("bag", metavar="BAG", type=Path, help="bag directory or .mcap file")
    parser.add_argument("--json", action="store_true", help="print one JSON object instead of text")
    parser.add_argument("--recover", action="store_true",
                        help="describe the intact part of a damaged bag and list its damage instead of failing")
    parser.add_argument("--verify", action="store_true", help="also read every chunk and check its CRC")
    parser.set_defaults(func=run)
    return parser


def _time_text(ns: int | None) -> str:
    from datetime import UTC, datetime  # here: this module loads for every --help

    if ns is None:
        return "-"
    stamp = datetime.fromtimestamp(ns // 1_000_000_000, tz=UTC).strftime("%b %d %Y %H:%M:%S")
    return f"{stamp}.{ns % 1_000_000_000:09d} UTC ({ns // 1_000_000_000}.{ns % 1_000_000_000:09d})"


def _size_text(size: int) -> str:
    for unit, scale in (("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if size >= scale:
            return f"{size / scale:.1f} {unit}"
    return f"{size} B"


def _qos_text(profiles: list[dict[str, Any]]) -> str:
    if not profiles:
        return "-"
    return "; ".join(f"{p['reliability']}, {p['durability']}, {p['history']}"
                     + (f" {p['depth']}" if p["history"] == "keep_last" else "") for p in profiles)


def describe(reader: Any) -> dict[str, Any]:
    """The JSON-ready description of an open :class:`~frictiondamper_ros.bag.reader.BagReader`."""
    import dataclasses  # here: this module loads for every --help, dataclasses brings inspect

    files = [dataclasses.asdict(info) | {"path": str(info.path), "compression": list(info.compression)}
             for info in reader.file_info]
    metadata = reader.metadata
    salvage = reader.salvage
    return {
        "path": str(reader.path),
        "storage_identifier": "mcap",
        "version": metadata.get("version") if metadata else None,
        "files": files,
        "size": sum(f["size"] for f in files),
        "compression": sorted({c for f in files for c in f["compression"]}),
        "duration_ns": reader.duration_ns,
        "start_time_ns": reader.start_time_ns,
        "end_time_ns": reader.end_time_ns,
        "message_count": reader.message_count,
        "topics": [{"name": t.name, "type": t.type_name, "count": t.message_count,
                    "serialization_format": t.serialization_format,
                    "offered_qos_profiles": [q.to_dict() for q in t.offered_qos_profiles],
                    "type_description_hash": t.type_description_hash} for t in reader.topics.values()],
        "damage": [dataclasses.asdict(d) | {"file": str(d.file)} for d in reader.damage],
        "salvage": None if salvage is None else {"messages_read": salvage.messages_read,
                                                 "messages_lost": salvage.messages_lost, "summary": str(salvage)},
    }


def format_text(info: dict[str, Any]) -> str:
    """``ros2 bag info``-like text of :func:`describe`'s result."""
    label = "{:<19}".format
    files = [f"{Path(f['path']).name} ({_size_text(f['size'])}, profile {f['profile'] or '-'}, "
             f"{', '.join(c or 'uncompressed' for c in f['compression']) or 'unchunked'}, {f['chunk_count']} chunks, "
             f"read {f['reading']})" for f in info["files"]]
    lines = [label("Files:") + files[0], *(label("") + line for line in files[1:]),
             label("Bag size:") + _size_text(info["size"]),
             label("Storage id:") + info["storage_identifier"]
             + (f" (metadata version {info['version']})" if info["version"] is not None else ""),
             label("Compression:") + (", ".join(c or "none" for c in info["compression"]) or "none"),
             label("Duration:") + f"{info['duration_ns'] / 1e9:.9f} s",
             label("Start:") + _time_text(info["start_time_ns"]),
             label("End:") + _time_text(info["end_time_ns"]),
             label("Messages:") + str(info["message_count"])]
    topics = [f"Topic: {t['name']} | Type: {t['type'] or '-'} | Count: {t['count']} | Serialization Format: "
              f"{t['serialization_format']} | QoS: {_qos_text(t['offered_qos_profiles'])}" for t in info["topics"]]
    lines += [label("Topic information:" if i == 0 else "") + line for i, line in enumerate(topics or ["-"])]
    lines += [label("Damage:" if i == 0 else "") + f"{d['description']} in {Path(d['file']).name}"
              for i, d in enumerate(info["damage"])]
    if info["salvage"] is not None:
        lines.append(label("Salvage:") + info["salvage"]["summary"].split(", in ")[0])
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    from frictiondamper_ros.bag.reader import BagReader

    reader = BagReader(args.bag, recover=args.recover)
    if args.verify:
        reader.verify()
    info = describe(reader)
    print(json.dumps(info, indent=2) if args.json else format_text(info))
    return 0
