"""Write serialized CDR messages to a rosbag2 MCAP bag: a directory, metadata.yaml, .mcap files.

Each ``.mcap`` file is chunked and compressed by the ``mcap`` package's
writer (profile ``ros2``, ``ros2msg`` schemas, ``cdr`` messages). A chunk
ends at ``chunk_size`` bytes or ``max_chunk_interval_s`` after its first
message, and goes to the operating system at once (no user-space buffer), so
after a kill -9 a file holds its header and every completed chunk: only the
chunk being filled (at most ``max_chunk_interval_s`` of messages) is lost.
``metadata.yaml`` is written at start, at each split, at most every
``metadata_interval_s`` as chunks complete, and at close. A failing write
(disk full, file size limit) truncates the file back to its last complete
chunk, so that what was written stays readable, and raises BagWriteError.
"""
from __future__ import annotations

import errno
import os
import shutil
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any, cast

from mcap.well_known import MessageEncoding, SchemaEncoding
from mcap.writer import CompressionType
from mcap.writer import Writer as McapWriter

from cephalopod_common.parameters import ParameterError, Parameters, param

from . import bag_metadata
from .bag_metadata import STATUS_KEY, BagInfo, FileInfo, TopicInfo, tally
from .bag_reader import unfinished
from .msg_definitions import schema_text, type_hash
from .qos_profiles import qos_list_to_yaml

COMPRESSIONS = {"zstd": CompressionType.ZSTD, "lz4": CompressionType.LZ4,
                "none": CompressionType.NONE}
LIBRARY = "cephalopod_logger (mcap-python)"
RECOVER_COMMAND = "bag_recover"


class BagWriteError(OSError):
    """The bag cannot be created or written; the message names the path and the cause."""

    def __str__(self) -> str:
        return str(self.strerror)


@dataclass(frozen=True)
class WriterOptions(Parameters):
    """How the bag is written. Sizes in bytes, durations in s; 0 means no limit."""

    chunk_size: int = param(512 * 1024, (1024, 2**31), "bytes", "MCAP chunk size")
    max_chunk_interval_s: float = param(1.0, (0.0, 86400.0), "s", "a chunk ends this long after its first "
                                        "message: what a kill -9 can lose at most (0: chunks end by size only)")
    compression: str = param("zstd", tuple(COMPRESSIONS), "", "MCAP chunk compression")
    max_file_size: int = param(0, (0, 2**62), "bytes", "a new .mcap file at this size (0: no limit; else at "
                               "least 2 chunks)")
    max_file_duration_s: float = param(0.0, (0.0, 1e9), "s", "a new .mcap file after this long (0: no limit)")
    metadata_interval_s: float = param(1.0, (1e-3, 3600.0), "s", "metadata.yaml is rewritten this often")

    def check(self) -> None:
        if self.max_file_size and self.max_file_size < 2 * self.chunk_size:
            raise ParameterError("max_file_size", f"{self.max_file_size} must be 0 or >= 2 * chunk_size = "
                                 f"{2 * self.chunk_size} bytes")


DEFAULT_OPTIONS = WriterOptions()
# The MCAP metadata record that says which clock the file's log times are: "simulated" (/clock)
# or "wall" (the middleware's receive times). Bags without it are older or recovered ones.
LOG_TIME_METADATA = "cephalopod"
LOG_TIME_KEY = "log_time_clock"
LOG_TIME_CLOCKS = ("simulated", "wall")


def finish_mcap(writer: McapWriter, info: BagInfo, log_time_clock: str | None = None) -> None:
    """End an MCAP file: the ``rosbag2`` metadata record (the bag as ``info`` describes it, as
    rosbag2's MCAP plugin writes it), the clock of its log times where known
    (:data:`LOG_TIME_METADATA`), then summary, footer and end magic."""
    writer.add_metadata("rosbag2", {"serialized_metadata": bag_metadata.to_serialized_metadata(info)})
    if log_time_clock is not None:
        writer.add_metadata(LOG_TIME_METADATA, {LOG_TIME_KEY: log_time_clock})
    writer.finish()


class _ChunkFile:
    """An unbuffered output file for the MCAP writer that tracks its last complete write."""

    def __init__(self, path: Path, on_written: Callable[[], None]):
        self.path = path
        self._fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o644)
        self._pos = 0
        self._on_written = on_written

    def write(self, data: bytes) -> int:
        if not data:
            return 0  # the mcap writer flushes an empty buffer before each chunk: nothing written
        view = memoryview(data)
        try:
            while view:
                n = os.write(self._fd, view)
                view = view[n:]
        except OSError:
            self._truncate_to_last_write()
            raise
        self._pos += len(data)
        self._on_written()
        return len(data)

    def _truncate_to_last_write(self) -> None:
        try:
            os.ftruncate(self._fd, self._pos)
        except OSError:
            pass  # the reader still stops at the last complete record

    def tell(self) -> int:
        return self._pos

    def flush(self) -> None:
        """Nothing is buffered here."""

    def close(self) -> None:
        os.close(self._fd)


class BagWriter:
    """A rosbag2 MCAP bag being written; not thread-safe (use it from one writer thread)."""

    def __init__(self, bag_dir: Path, options: WriterOptions = DEFAULT_OPTIONS):
        self.bag_dir = Path(bag_dir)
        self.options = options
        self._topics: dict[str, TopicInfo] = {}
        self._files: list[FileInfo] = []
        self._durable = BagInfo([], [])
        self._mcap: McapWriter | None = None
        self._out: _ChunkFile | None = None
        self._channels: dict[str, int] = {}
        self._last_metadata = 0.0
        self._chunk_started: float | None = None  # monotonic time of the open chunk's first message
        self._status = "recording"
        self.log_time_clock = "wall"   # LOG_TIME_CLOCKS: set by the recorder; written as each file ends
        self._create_dir()
        self._open_file()

    # -- set-up -------------------------------------------------------------
    def _create_dir(self) -> None:
        if self.bag_dir.is_dir() and (why := unfinished(self.bag_dir)):
            raise BagWriteError(errno.EEXIST, f"output {self.bag_dir} holds an unfinished bag ({why}); "
                                f"recover it with '{RECOVER_COMMAND} {self.bag_dir}', or choose a "
                                "new bag directory")
        if self.bag_dir.exists() and (not self.bag_dir.is_dir() or any(self.bag_dir.iterdir())):
            raise BagWriteError(errno.EEXIST, f"output {self.bag_dir} exists and is not an empty "
                                "directory; choose a new bag directory")
        try:
            self.bag_dir.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise BagWriteError(exc.errno, f"cannot create bag directory {self.bag_dir}: "
                                f"{exc.strerror}") from exc
        if not os.access(self.bag_dir, os.W_OK):
            raise BagWriteError(errno.EACCES, f"bag directory {self.bag_dir} is not writable")
        free = shutil.disk_usage(self.bag_dir).free
        if free < 4 * self.options.chunk_size:
            raise BagWriteError(errno.ENOSPC, f"only {free} bytes free on the disk of "
                                f"{self.bag_dir}; need at least {4 * self.options.chunk_size}")

    def _open_file(self) -> None:
        index = len(self._files)
        rel = f"{self.bag_dir.name}_{index}.mcap"
        now = time.time_ns()
        try:
            self._out = _ChunkFile(self.bag_dir / rel, self._on_chunk_written)
            self._files.append(FileInfo(rel, now, now))
            self._durable.files.append(FileInfo(rel, now, now))
            self._mcap = McapWriter(cast(IO[Any], self._out), chunk_size=self.options.chunk_size,
                                    compression=COMPRESSIONS[self.options.compression])
            self._mcap.start(profile="ros2", library=LIBRARY)
            self._channels = {}
            for topic in self._topics.values():
                self._register(topic)
        except OSError as exc:
            self._fail(exc)
        self._write_metadata()

    def add_topic(self, name: str, type_name: str, offered_qos: list[dict[str, Any]]) -> None:
        """Declare a topic before its first message; its schema comes from the installed .msg."""
        if name in self._topics:
            return
        if self._mcap is None:
            raise BagWriteError(errno.EBADF, f"bag {self.bag_dir} is closed ({self._status})")
        topic = TopicInfo(name, type_name, offered_qos, type_hash(type_name))
        schema_text(type_name)  # fail here, not at the first message, if the type is unknown
        self._topics[name] = topic
        self._durable.topics.append(
            TopicInfo(name, type_name, offered_qos, topic.type_description_hash))
        self._register(topic)
        self._write_metadata()

    def _register(self, topic: TopicInfo) -> None:
        assert self._mcap is not None
        schema_id = self._mcap.register_schema(
            topic.type, SchemaEncoding.ROS2, schema_text(topic.type).encode())
        self._channels[topic.name] = self._mcap.register_channel(
            topic.name, MessageEncoding.CDR, schema_id,
            {"offered_qos_profiles": qos_list_to_yaml(topic.offered_qos_profiles),
             "topic_type_hash": topic.type_description_hash})

    # -- writing ------------------------------------------------------------
    def write(self, topic: str, data: bytes, log_time_ns: int, publish_time_ns: int) -> None:
        """Append one serialized message; may split the bag before it."""
        if self._mcap is None:
            raise BagWriteError(errno.EBADF, f"bag {self.bag_dir} is closed ({self._status})")
        current = self._files[-1]
        if current.message_count and self._split_due(current, log_time_ns):
            self._split()
            current = self._files[-1]
        tally(current, self._topics[topic], log_time_ns)
        if self._chunk_started is None:
            self._chunk_started = time.monotonic()
        try:
            self._mcap.add_message(self._channels[topic], log_time_ns, data, publish_time_ns)
        except OSError as exc:
            self._fail(exc)
        self.flush_if_due()

    def flush_if_due(self) -> None:
        """End the open chunk if its first message is ``max_chunk_interval_s`` old."""
        interval = self.options.max_chunk_interval_s
        if (self._mcap is None or self._chunk_started is None or not interval
                or time.monotonic() - self._chunk_started < interval):
            return
        try:
            self._mcap.flush()
        except OSError as exc:
            self._fail(exc)

    def _split_due(self, current: FileInfo, log_time_ns: int) -> bool:
        opts = self.options
        assert self._out is not None
        if opts.max_file_size and self._out.tell() + opts.chunk_size > opts.max_file_size:
            return True
        return bool(opts.max_file_duration_s) and (
            log_time_ns - current.starting_time_ns >= opts.max_file_duration_s * 1e9)

    def _split(self) -> None:
        self._finish_file()
        self._open_file()

    def _on_chunk_written(self) -> None:
        """Everything added so far is in the file: it would survive a kill -9."""
        self._chunk_started = None
        for live, durable in zip(self._files, self._durable.files, strict=True):
            durable.starting_time_ns, durable.end_time_ns = live.starting_time_ns, live.end_time_ns
            durable.message_count = live.message_count
        for topic in self._durable.topics:
            topic.message_count = self._topics[topic.name].message_count
        if time.monotonic() - self._last_metadata >= self.options.metadata_interval_s:
            self._write_metadata()

    def _write_metadata(self, info: BagInfo | None = None) -> None:
        info = info or BagInfo(self._durable.topics, self._durable.files)
        info.custom_data = {STATUS_KEY: self._status}
        self._last_metadata = time.monotonic()
        try:
            bag_metadata.write(self.bag_dir, info)
        except OSError as exc:
            if self._status == "recording":
                raise BagWriteError(exc.errno, f"writing {self.bag_dir / bag_metadata.METADATA_FILE} "
                                    f"failed: {exc.strerror or exc}") from exc

    def _finish_file(self) -> None:
        assert self._mcap is not None and self._out is not None
        try:
            finish_mcap(self._mcap, BagInfo(list(self._topics.values()), self._files,
                                            {STATUS_KEY: self._status}), self.log_time_clock)
        except OSError as exc:
            self._fail(exc)
        self._out.close()
        self._mcap = self._out = None

    def _fail(self, exc: OSError) -> None:
        """Stop writing: keep the complete chunks, record the failure, raise BagWriteError."""
        path = self._out.path if self._out else self.bag_dir
        if self._out is not None:
            self._out.close()
        self._mcap = self._out = None
        self._status = f"write error: {exc.strerror or exc}"
        self._write_metadata()
        raise BagWriteError(exc.errno, f"writing {path} failed: {exc.strerror or exc}; "
                            "the bag keeps every chunk completed before the failure") from exc

    # -- closing ------------------------------------------------------------
    def close(self) -> BagInfo:
        """Finish the open file (footer and index) and write the final metadata.yaml."""
        if self._mcap is not None:
            self._status = "closed"
            self._finish_file()
            self._write_metadata(BagInfo(list(self._topics.values()), self._files))
        return BagInfo(list(self._topics.values()), self._files, {STATUS_KEY: self._status})

    @property
    def status(self) -> str:
        return self._status

    @property
    def topics(self) -> dict[str, TopicInfo]:
        return self._topics
