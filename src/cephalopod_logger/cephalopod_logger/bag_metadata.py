"""rosbag2 ``metadata.yaml`` (version 9, ROS 2 Jazzy) for an MCAP bag: build, write, read."""
from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

METADATA_FILE = "metadata.yaml"
METADATA_VERSION = 9
STATUS_KEY = "cephalopod_logger.status"  # in custom_data: recording, closed, write error: ...
# libyaml's emitter where PyYAML has it (its wheels do): the same text as yaml.safe_dump in about a
# fifth of the CPU; the recording bag's metadata.yaml is rewritten every second.
SAFE_DUMPER = getattr(yaml, "CSafeDumper", yaml.SafeDumper)


@dataclass
class TopicInfo:
    """One recorded topic: its type, offered QoS (rosbag2 mappings), type hash, count."""

    name: str
    type: str
    offered_qos_profiles: list[dict[str, Any]]
    type_description_hash: str
    message_count: int = 0


@dataclass
class FileInfo:
    """One ``.mcap`` file of the bag: relative path, time span (ns), count."""

    path: str
    starting_time_ns: int
    end_time_ns: int
    message_count: int = 0


def tally(file: FileInfo, topic: TopicInfo, log_time_ns: int, count: int = 1) -> None:
    """Count ``count`` messages of ``topic`` logged at ``log_time_ns`` (ns): into the file's count and
    time span and the topic's count. The writer, bag_recover and bag_info count with it."""
    if file.message_count == 0:
        file.starting_time_ns = file.end_time_ns = log_time_ns
    file.starting_time_ns = min(file.starting_time_ns, log_time_ns)
    file.end_time_ns = max(file.end_time_ns, log_time_ns)
    file.message_count += count
    topic.message_count += count


@dataclass
class BagInfo:
    """What metadata.yaml says about a bag."""

    topics: list[TopicInfo]
    files: list[FileInfo]
    custom_data: dict[str, str] = field(default_factory=dict)

    @property
    def message_count(self) -> int:
        return sum(f.message_count for f in self.files)

    @property
    def starting_time_ns(self) -> int:
        return min((f.starting_time_ns for f in self.files), default=0)

    @property
    def end_time_ns(self) -> int:
        return max((f.end_time_ns for f in self.files), default=0)


def to_dict(info: BagInfo) -> dict[str, Any]:
    """The ``rosbag2_bagfile_information`` document."""
    start = info.starting_time_ns
    return {"rosbag2_bagfile_information": {
        "version": METADATA_VERSION,
        "storage_identifier": "mcap",
        "duration": {"nanoseconds": max(0, info.end_time_ns - start)},
        "starting_time": {"nanoseconds_since_epoch": start},
        "message_count": info.message_count,
        "topics_with_message_count": [{
            "topic_metadata": {
                "name": t.name, "type": t.type, "serialization_format": "cdr",
                "offered_qos_profiles": t.offered_qos_profiles,
                "type_description_hash": t.type_description_hash,
            },
            "message_count": t.message_count,
        } for t in info.topics],
        "compression_format": "",
        "compression_mode": "",
        "relative_file_paths": [f.path for f in info.files],
        "files": [{
            "path": f.path,
            "starting_time": {"nanoseconds_since_epoch": f.starting_time_ns},
            "duration": {"nanoseconds": max(0, f.end_time_ns - f.starting_time_ns)},
            "message_count": f.message_count,
        } for f in info.files],
        "custom_data": dict(info.custom_data) or None,
        "ros_distro": os.environ.get("ROS_DISTRO", "jazzy"),
    }}


def to_yaml(info: BagInfo) -> str:
    """The metadata.yaml text."""
    return yaml.dump(to_dict(info), Dumper=SAFE_DUMPER, sort_keys=False)


def to_serialized_metadata(info: BagInfo) -> str:
    """The MCAP ``rosbag2`` metadata record's ``serialized_metadata``: the same fields without
    the ``rosbag2_bagfile_information`` root, as rosbag2's MCAP plugin writes and reads it."""
    return yaml.dump(to_dict(info)["rosbag2_bagfile_information"], Dumper=SAFE_DUMPER, sort_keys=False)


def write(bag_dir: Path, info: BagInfo) -> None:
    """Write ``bag_dir/metadata.yaml`` atomically (a crash leaves the old or the new one)."""
    tmp = bag_dir / (METADATA_FILE + ".tmp")
    with open(tmp, "w") as handle:
        handle.write(to_yaml(info))
    os.replace(tmp, bag_dir / METADATA_FILE)


def read(bag_dir: Path) -> BagInfo:
    """Parse ``bag_dir/metadata.yaml``; ValueError naming the field when it is malformed."""
    path = bag_dir / METADATA_FILE
    try:
        doc = yaml.safe_load(path.read_text())["rosbag2_bagfile_information"]
        topics = [TopicInfo(
            name=t["topic_metadata"]["name"], type=t["topic_metadata"]["type"],
            offered_qos_profiles=_qos_list(t["topic_metadata"].get("offered_qos_profiles")),
            type_description_hash=t["topic_metadata"].get("type_description_hash", ""),
            message_count=int(t["message_count"]),
        ) for t in doc.get("topics_with_message_count") or []]
        files = [FileInfo(
            path=f["path"], starting_time_ns=int(f["starting_time"]["nanoseconds_since_epoch"]),
            end_time_ns=int(f["starting_time"]["nanoseconds_since_epoch"])
            + int(f["duration"]["nanoseconds"]),
            message_count=int(f["message_count"]),
        ) for f in doc.get("files") or []]
        if not files:
            files = [FileInfo(p, 0, 0) for p in doc.get("relative_file_paths") or []]
        custom = {str(k): str(v) for k, v in (doc.get("custom_data") or {}).items()}
    except (KeyError, TypeError, ValueError, yaml.YAMLError) as exc:
        raise ValueError(f"{path}: not a rosbag2 metadata file ({type(exc).__name__}: {exc})") from exc
    return BagInfo(topics, files, custom)


def _qos_list(value: Any) -> list[dict[str, Any]]:
    """Version 9 stores a list; versions 4-8 a YAML string of it."""
    if isinstance(value, str):
        value = yaml.safe_load(value) if value.strip() else []
    return list(value or [])
