"""Read a rosbag2 MCAP bag (a bag directory or one .mcap file), complete or cut short.

The one place where replay, export and compare open bags. Files are read
sequentially with the ``mcap`` stream reader, so a file whose recorder was
killed (no footer, a partial last chunk) yields every message of its
complete chunks and a warning instead of a traceback. Messages are decoded
with ``mcap_ros2``'s decoder on demand.
"""
from __future__ import annotations

import heapq
import itertools
import logging
import struct
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from mcap.exceptions import InvalidMagic, McapError
from mcap.reader import make_reader
from mcap.records import Channel, Message, Schema
from mcap.stream_reader import StreamReader
from mcap_ros2.decoder import DecoderFactory

from . import bag_metadata
from .bag_metadata import BagInfo

LOG = logging.getLogger(__name__)
MCAP_MAGIC = b"\x89MCAP0\r\n"
REORDER_WINDOW_NS = 1_000_000_000  # messages within 1 s of each other are put in log-time order


class BagError(Exception):
    """The path is not a readable bag; the message says why."""


@dataclass
class BagMessage:
    """One recorded message: serialized CDR bytes and how to decode them."""

    topic: str
    type: str
    log_time_ns: int
    publish_time_ns: int
    data: bytes
    _decoder: Callable[[bytes], Any] = field(repr=False)

    def decode(self) -> Any:
        """The message as an object with the .msg's field names (mcap_ros2)."""
        return self._decoder(self.data)


def truncation_errors() -> tuple[type[BaseException], ...]:
    """The exceptions mcap's readers raise where a file is cut short."""
    errors: list[type[BaseException]] = [McapError, EOFError, struct.error, ValueError]
    try:
        import zstandard
        errors.append(zstandard.ZstdError)
    except ImportError:
        pass
    return tuple(errors)


class Bag:
    """A bag opened for reading: ``Bag(path).messages(topics)``."""

    def __init__(self, path: str | Path):
        self.path = Path(path)
        self.info: BagInfo | None = None
        self.warnings: list[str] = []
        if not self.path.exists():
            raise BagError(f"bag {self.path} does not exist")
        if self.path.is_dir():
            self.files = self._files_of_dir()
        elif self.path.is_file():
            self._check_magic(self.path)
            self.files = [self.path]
        else:
            raise BagError(f"bag {self.path} is neither a directory nor a file")
        self._topics: dict[str, str] | None = None

    def _files_of_dir(self) -> list[Path]:
        meta = self.path / bag_metadata.METADATA_FILE
        if meta.is_file():
            try:
                self.info = bag_metadata.read(self.path)
            except ValueError as exc:
                raise BagError(str(exc)) from exc
            files = [self.path / f.path for f in self.info.files]
            missing = [str(f) for f in files if not f.is_file()]
            if missing:
                raise BagError(f"bag {self.path}: metadata.yaml lists missing files {missing}")
        else:
            files = sorted(self.path.glob("*.mcap"), key=_split_index)
            if not files:
                raise BagError(f"{self.path} is not a bag: no metadata.yaml and no .mcap file")
            self._warn(f"bag {self.path} has no metadata.yaml (recorder killed at start?); "
                       f"reading {len(files)} .mcap file(s)")
        readable = []
        for f in files:
            if f.stat().st_size == 0:
                self._warn(f"{f} is empty (recorder killed as it opened it): skipped")
                continue
            self._check_magic(f)
            readable.append(f)
        if not readable:
            raise BagError(f"bag {self.path}: every .mcap file is empty")
        return readable

    def _check_magic(self, path: Path) -> None:
        with open(path, "rb") as handle:
            head = handle.read(len(MCAP_MAGIC))
        if head != MCAP_MAGIC:
            raise BagError(f"{path} is not an MCAP file (it does not start with the MCAP magic)"
                           if head else f"{path} is empty (recorder killed before writing?)")

    def _warn(self, text: str) -> None:
        """Log a warning once (each pass over a cut-short file finds the same end)."""
        if text in self.warnings:
            return
        self.warnings.append(text)
        LOG.warning(text)

    def topics(self) -> dict[str, str]:
        """Recorded topics and their types: from metadata.yaml, else from the files' channels."""
        if self._topics is None:
            if self.info is not None:
                self._topics = {t.name: t.type for t in self.info.topics}
            else:
                self._topics = {}
                for path in self.files:
                    for schema, channel in self._channels_of(path):
                        self._topics.setdefault(channel.topic, schema.name)
        return dict(self._topics)

    def offered_qos(self, topic: str) -> list[dict[str, Any]]:
        """The QoS profiles the recorded publishers offered (empty when unknown)."""
        for t in self.info.topics if self.info else []:
            if t.name == topic:
                return t.offered_qos_profiles
        return []

    def check_topics(self, wanted: Iterable[str]) -> list[str]:
        """``wanted`` if every topic is in the bag, else BagError naming the unknown ones."""
        wanted = list(wanted)
        known = self.topics()
        unknown = [t for t in wanted if t not in known]
        if unknown:
            raise BagError(f"topic(s) {unknown} not in bag {self.path}; it has {sorted(known)}")
        return wanted

    def _channels_of(self, path: Path) -> Iterator[tuple[Schema, Channel]]:
        schemas: dict[int, Schema] = {}
        for record in self.records(path, warn=False):
            if isinstance(record, Schema):
                schemas[record.id] = record
            elif isinstance(record, Channel) and record.schema_id in schemas:
                yield schemas[record.schema_id], record

    def records(self, path: Path, warn: bool = True) -> Iterator[Any]:
        """The records of one of the bag's files in file order (chunks decompressed), up to the
        last complete one; a warning (``warn``) says where a cut-short file ends."""
        count = 0
        last_log = 0
        with open(path, "rb") as handle:
            try:
                for record in StreamReader(handle, validate_crcs=True).records:
                    if isinstance(record, Message):
                        count += 1
                        last_log = record.log_time
                    yield record
            except InvalidMagic:
                if warn:
                    self._warn(f"{path}: no MCAP magic at its end after {count} messages; "
                               "file is damaged")
            except truncation_errors() as exc:
                if warn:
                    self._warn(
                        f"{path} ends without its footer after {count} messages (last log time "
                        f"{last_log * 1e-9:.3f} s): the recorder was killed or its disk filled; "
                        f"read every complete chunk, the rest is lost ({type(exc).__name__})")

    def messages(self, topics: Iterable[str] | None = None) -> Iterator[BagMessage]:
        """Messages of ``topics`` (all when None) in log-time order, file after file."""
        wanted = set(self.check_topics(topics)) if topics is not None else None
        for path in self.files:
            yield from _reordered(self._file_messages(path, wanted))

    def _file_messages(self, path: Path, wanted: set[str] | None) -> Iterator[BagMessage]:
        factory = DecoderFactory()  # schema ids are per file: one decoder cache per file
        schemas: dict[int, Schema] = {}
        channels: dict[int, tuple[Channel, Callable[[bytes], Any] | None, str]] = {}
        for record in self.records(path):
            if isinstance(record, Schema):
                schemas[record.id] = record
            elif isinstance(record, Channel):
                schema = schemas.get(record.schema_id)
                decoder = factory.decoder_for(record.message_encoding, schema)
                channels[record.id] = (record, decoder, schema.name if schema else "")
            elif isinstance(record, Message):
                if record.channel_id not in channels:
                    self._warn(f"{path}: message on unknown channel {record.channel_id}: skipped")
                    continue
                channel, decoder, type_name = channels[record.channel_id]
                if wanted is not None and channel.topic not in wanted:
                    continue
                yield BagMessage(channel.topic, type_name, record.log_time, record.publish_time,
                                 record.data, decoder or _no_decoder(channel.topic))


def file_complete(path: Path) -> bool:
    """Whether an MCAP file was closed: its summary, footer and end magic are there."""
    errors: tuple[type[BaseException], ...] = (OSError, *truncation_errors())
    try:
        with open(path, "rb") as handle:
            return make_reader(handle).get_summary() is not None
    except errors:
        return False


def unfinished(bag_dir: Path) -> str | None:
    """Why ``bag_dir`` holds an unfinished bag (a logger killed, a disk that filled, or a
    recording still going on); None when it holds no bag or a closed one."""
    bag_dir = Path(bag_dir)
    files = sorted(bag_dir.glob("*.mcap"), key=_split_index)
    has_meta = (bag_dir / bag_metadata.METADATA_FILE).is_file()
    if not files and not has_meta:
        return None
    incomplete = [f.name for f in files if not file_complete(f)]
    if incomplete:
        return f"{', '.join(incomplete)} ends without its footer"
    if not has_meta:
        return f"it has no {bag_metadata.METADATA_FILE}"
    try:
        status = bag_metadata.read(bag_dir).custom_data.get(bag_metadata.STATUS_KEY)
    except ValueError as exc:
        return str(exc)
    return f"{bag_metadata.METADATA_FILE} says status: {status}" if status == "recording" else None


def _no_decoder(topic: str) -> Callable[[bytes], Any]:
    def fail(_data: bytes) -> Any:
        raise BagError(f"topic {topic}: no ros2msg schema to decode its messages")
    return fail


def _reordered(messages: Iterator[BagMessage]) -> Iterator[BagMessage]:
    """Restore log-time order across topics within a window (the writer interleaves callbacks)."""
    heap: list[tuple[int, int, BagMessage]] = []
    counter = itertools.count()
    for msg in messages:
        heapq.heappush(heap, (msg.log_time_ns, next(counter), msg))
        while heap and heap[0][0] < msg.log_time_ns - REORDER_WINDOW_NS:
            yield heapq.heappop(heap)[2]
    while heap:
        yield heapq.heappop(heap)[2]


def _split_index(path: Path) -> tuple[int, str]:
    stem = path.stem.rsplit("_", 1)
    return (int(stem[1]) if len(stem) == 2 and stem[1].isdigit() else 0, path.name)
