"""``bag_info``: what ``ros2 bag info`` prints for a bag directory, closed or unfinished.

For a closed bag the figures are metadata.yaml's (as for ``ros2 bag info``),
the chunk compression the files' summaries. For an unfinished bag (logger
killed, disk full, or still recording) they come from a scan of the files up
to their last complete chunk, and the output says so and names the
recovery command.

    bag_info BAG_DIR
"""
from __future__ import annotations

import argparse
import logging
import os
import sys
from collections.abc import Sequence
from datetime import UTC, datetime
from pathlib import Path

from mcap.reader import make_reader
from mcap.records import Channel, Chunk, Message, Schema
from mcap.stream_reader import StreamReader

from .bag_metadata import BagInfo, FileInfo, TopicInfo, tally
from .bag_reader import Bag, BagError, file_complete, truncation_errors, unfinished
from .bag_writer import LOG_TIME_KEY, LOG_TIME_METADATA, RECOVER_COMMAND


def _size(n: int) -> str:
    """A size in B, KiB, MiB or GiB."""
    if n < 1024:
        return f"{n} B"
    size = float(n)
    for unit in ("KiB", "MiB", "GiB"):
        size /= 1024
        if size < 1024 or unit == "GiB":
            break
    return f"{size:.1f} {unit}"


def _time(ns: int) -> str:
    t = datetime.fromtimestamp(ns // 10**9, UTC)
    return f"{t:%b %d %Y %H:%M:%S}.{ns % 10**9:09d} UTC ({ns // 10**9}.{ns % 10**9:09d})"


def _compressions(path: Path) -> set[str]:
    """The chunk compressions of one file (from its summary, else from its chunks)."""
    if file_complete(path):
        with open(path, "rb") as handle:
            summary = make_reader(handle).get_summary()
        return {c.compression or "none" for c in summary.chunk_indexes} if summary else set()
    found: set[str] = set()
    with open(path, "rb") as handle:
        try:
            for record in StreamReader(handle, emit_chunks=True).records:
                if isinstance(record, Chunk):
                    found.add(record.compression or "none")
        except truncation_errors():
            pass  # the end of a cut-short file
    return found


def scanned_info(bag: Bag) -> BagInfo:
    """Topics, counts and times as the files hold them, up to their last complete chunk."""
    topics: dict[str, TopicInfo] = {}
    files = []
    for path in bag.files:
        file = FileInfo(path.name, 0, 0)
        schemas: dict[int, str] = {}
        channels: dict[int, str] = {}
        for record in bag.records(path, warn=False):
            if isinstance(record, Schema):
                schemas[record.id] = record.name
            elif isinstance(record, Channel):
                channels[record.id] = record.topic
                topics.setdefault(record.topic, TopicInfo(
                    record.topic, schemas.get(record.schema_id, ""), [],
                    record.metadata.get("topic_type_hash", "")))
            elif isinstance(record, Message) and record.channel_id in channels:
                tally(file, topics[channels[record.channel_id]], record.log_time)
        files.append(file)
    return BagInfo(list(topics.values()), files)


def log_time_clock(bag: Bag) -> str:
    """Which clock the log times are, as the files' metadata record says; 'not recorded' where none does."""
    clocks = set()
    for path in bag.files:
        if not file_complete(path):
            continue   # an unfinished file has no summary to find its metadata by
        with open(path, "rb") as f:
            for record in make_reader(f).iter_metadata():
                if record.name == LOG_TIME_METADATA:
                    clocks.add(record.metadata.get(LOG_TIME_KEY, ""))
    return ", ".join(sorted(clocks)) or "not recorded (an older or a recovered bag)"


def describe(bag_dir: Path) -> str:
    """The ``ros2 bag info`` text of ``bag_dir``."""
    bag = Bag(bag_dir)
    why = unfinished(bag_dir) if Path(bag_dir).is_dir() else "a single .mcap file"
    info = bag.info if why is None and bag.info is not None else scanned_info(bag)
    status = "closed" if why is None else f"UNFINISHED: {why}"
    if why is not None and Path(bag_dir).is_dir():
        status += (f"; the figures below are what its complete chunks hold; recover it with "
                   f"'{RECOVER_COMMAND} {bag_dir}'")
    compressions = sorted(set().union(*(_compressions(p) for p in bag.files)))
    pad = " " * 19
    topic_lines = [f"Topic: {t.name} | Type: {t.type} | Count: {t.message_count} | "
                   "Serialization Format: cdr" for t in info.topics]
    duration = max(0, info.end_time_ns - info.starting_time_ns)
    lines = [
        f"Files:             {(chr(10) + pad).join(p.name for p in bag.files)}",
        f"Bag size:          {_size(sum(p.stat().st_size for p in bag.files))}",
        "Storage id:        mcap",
        f"ROS Distro:        {os.environ.get('ROS_DISTRO', 'jazzy')}",
        f"Duration:          {duration // 10**9}.{duration % 10**9:09d}s",
        f"Log times:         {log_time_clock(bag)}",
        f"Start:             {_time(info.starting_time_ns)}",
        f"End:               {_time(info.end_time_ns)}",
        f"Messages:          {info.message_count}",
        f"Topic information: {(chr(10) + pad).join(topic_lines)}",
        f"Compression:       {', '.join(compressions) or 'none'} (MCAP chunks; no file compression)",
        f"Status:            {status}",
    ]
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="bag_info", description="Print what ros2 bag info "
                                     "prints for a bag directory; also for an unfinished bag.")
    parser.add_argument("bag", type=Path, help="bag directory (or one .mcap file)")
    args = parser.parse_args(argv)
    logging.basicConfig(format="bag_info: %(levelname)s: %(message)s", level=logging.ERROR)
    try:
        print(describe(args.bag))
    except (BagError, OSError, ValueError) as exc:
        print(f"bag_info: error: {exc}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
