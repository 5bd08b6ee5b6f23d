"""The bag format: rosbag2 layout, MCAP read back with the mcap reader and mcap_ros2 decoder."""
from __future__ import annotations

import os
import subprocess
import sys

import pytest
import yaml
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReaderError

from cephalopod_logger import bag_metadata
from cephalopod_logger.bag_metadata import STATUS_KEY, BagInfo, FileInfo, TopicInfo
from cephalopod_logger.bag_reader import Bag, BagError, unfinished
from cephalopod_logger.bag_recover import recover
from cephalopod_logger.bag_writer import BagWriteError, BagWriter

T0 = 1_700_000_000_000_000_000


def mantle_states(n: int, rate_hz: float = 200.0):
    from cephalopod_msgs.msg import MantleState
    for k in range(n):
        msg = MantleState(velocity=0.01 * k, r=[0.04 + 1e-4 * i for i in range(63)],
                          z=[-0.002 * i for i in range(63)])
        msg.header.stamp.sec, msg.header.frame_id = k, "body"
        yield "/cephalopod/mantle/state", msg, T0 + int(k * 1e9 / rate_hz)


def test_bag_reads_back_with_mcap_and_decodes_with_mcap_ros2_and_rosbags(write_bag, rosbags):
    from std_msgs.msg import Float64
    items = list(mantle_states(300)) + [("/cephalopod/motor/voltage_cmd", Float64(data=float(k)),
                                         T0 + k * 10_000_000) for k in range(100)]
    bag_dir = write_bag("b", items)
    meta = yaml.safe_load((bag_dir / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    assert meta["version"] == 9 and meta["storage_identifier"] == "mcap"
    assert meta["message_count"] == 400
    assert meta["relative_file_paths"] == ["b_0.mcap"]
    topics = {t["topic_metadata"]["name"]: t for t in meta["topics_with_message_count"]}
    mantle = topics["/cephalopod/mantle/state"]
    assert mantle["message_count"] == 300
    assert mantle["topic_metadata"]["type"] == "cephalopod_msgs/msg/MantleState"
    assert mantle["topic_metadata"]["serialization_format"] == "cdr"
    assert mantle["topic_metadata"]["type_description_hash"].startswith("RIHS01_")

    with open(bag_dir / "b_0.mcap", "rb") as handle:
        reader = make_reader(handle, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == "ros2"
        summary = reader.get_summary()
        assert summary is not None and summary.statistics.message_count == 400
        assert summary.chunk_indexes and all(c.compression == "zstd" for c in summary.chunk_indexes)
        schema = next(s for s in summary.schemas.values()
                      if s.name == "cephalopod_msgs/msg/MantleState")
        assert schema.encoding == "ros2msg"
        text = schema.data.decode()
        assert "float64[] r" in text and "MSG: std_msgs/Header" in text
        assert "MSG: builtin_interfaces/Time" in text
        channel = next(c for c in summary.channels.values()
                       if c.topic == "/cephalopod/mantle/state")
        assert channel.metadata["topic_type_hash"] == mantle["topic_metadata"]["type_description_hash"]
        assert yaml.safe_load(channel.metadata["offered_qos_profiles"]) == []
        # the record rosbag2's MCAP plugin decodes as BagMetadata: no root key
        record = next(m for m in reader.iter_metadata() if m.name == "rosbag2")
        serialized = yaml.safe_load(record.metadata["serialized_metadata"])
        assert serialized["version"] == 9 and serialized["message_count"] == 400
        assert serialized["custom_data"] == {"cephalopod_logger.status": "closed"}
        decoded = [(c.topic, m) for _, c, _, m in reader.iter_decoded_messages()]
    mantle_msgs = [m for t, m in decoded if t == "/cephalopod/mantle/state"]
    assert len(mantle_msgs) == 300
    assert mantle_msgs[7].velocity == pytest.approx(0.07)
    assert mantle_msgs[7].header.stamp.sec == 7 and mantle_msgs[7].header.frame_id == "body"
    assert len(mantle_msgs[0].r) == 63 and mantle_msgs[0].z[10] == pytest.approx(-0.02)
    volts = [m.data for t, m in decoded if t == "/cephalopod/motor/voltage_cmd"]
    assert volts == [float(k) for k in range(100)]
    # the independent reader: the same values (and the type hashes, checked by the fixture)
    independent = rosbags(bag_dir)
    assert [m.data for m in independent["/cephalopod/motor/voltage_cmd"]] == volts
    mantle_rb = independent["/cephalopod/mantle/state"]
    assert [m.velocity for m in mantle_rb] == [m.velocity for m in mantle_msgs]
    assert mantle_rb[7].header.stamp.sec == 7 and list(mantle_rb[0].r) == list(mantle_msgs[0].r)


def test_metadata_yaml_is_the_text_pyyaml_itself_writes():
    """metadata.yaml comes from libyaml's emitter where PyYAML has it: the same text as PyYAML's own."""
    from rclpy.qos import QoSProfile

    from cephalopod_logger.qos_profiles import qos_to_dict

    info = BagInfo([TopicInfo("/cephalopod/mantle/state", "cephalopod_msgs/msg/MantleState",
                              [qos_to_dict(QoSProfile(depth=10))] * 2, "RIHS01_" + "ab" * 32, 3)],
                   [FileInfo("b_0.mcap", T0, T0 + 5, 3)], {STATUS_KEY: "write error: No space left on device"})
    assert bag_metadata.to_yaml(info) == yaml.safe_dump(bag_metadata.to_dict(info), sort_keys=False)
    assert bag_metadata.to_serialized_metadata(info) == yaml.safe_dump(
        bag_metadata.to_dict(info)["rosbag2_bagfile_information"], sort_keys=False)


def test_split_by_size_and_by_duration(write_bag, rosbags):
    by_size = write_bag("s", mantle_states(2000), chunk_size=16 * 1024, max_file_size=64 * 1024)
    by_time = write_bag("d", mantle_states(2000), max_file_duration_s=2.0)  # 10 s at 200 Hz
    for bag_dir, files in ((by_size, None), (by_time, 5)):
        bag = Bag(bag_dir)
        assert len(bag.files) > 1 and (files is None or len(bag.files) == files)
        assert [m.decode().velocity for m in bag.messages()] == pytest.approx(
            [0.01 * k for k in range(2000)])
        assert bag.info.message_count == 2000 and not bag.warnings
        assert [m.velocity for m in rosbags(bag_dir)["/cephalopod/mantle/state"]] == pytest.approx(
            [0.01 * k for k in range(2000)])
    assert all(os.path.getsize(f) <= 64 * 1024 + 16 * 1024 for f in Bag(by_size).files)


def test_truncated_file_reads_up_to_its_last_complete_chunk_and_recovers(write_bag, rosbags):
    bag_dir = write_bag("t", mantle_states(3000), chunk_size=32 * 1024)
    mcap_file = bag_dir / "t_0.mcap"
    data = mcap_file.read_bytes()
    mcap_file.write_bytes(data[: len(data) // 2])
    bag = Bag(bag_dir)
    got = [m.decode().velocity for m in bag.messages()]
    assert 0 < len(got) < 3000
    assert got == pytest.approx([0.01 * k for k in range(len(got))])  # a prefix, in order
    assert any("ends without its footer" in w for w in bag.warnings)
    assert unfinished(bag_dir) == "t_0.mcap ends without its footer"
    with pytest.raises(AnyReaderError, match="magic"):
        rosbags(bag_dir)  # what a reader that seeks to the summary makes of it
    with pytest.raises(BagWriteError, match="holds an unfinished bag.*bag_recover"):
        BagWriter(bag_dir)

    info, reports = recover(bag_dir)
    assert [(r.path, r.complete, r.messages) for r in reports] == [("t_0.mcap", False, len(got))]
    assert unfinished(bag_dir) is None and not Bag(bag_dir).warnings
    assert info.message_count == len(got) and info.custom_data[STATUS_KEY] == "closed"
    velocities = [m.velocity for m in rosbags(bag_dir)["/cephalopod/mantle/state"]]
    assert velocities == pytest.approx(got)
    with open(mcap_file, "rb") as handle:
        summary = make_reader(handle).get_summary()
    assert summary.statistics.message_count == len(got)
    with pytest.raises(BagError, match="not an unfinished bag"):
        recover(bag_dir)


def test_split_bag_with_a_cut_last_file_recovers_into_a_new_directory(write_bag, tmp_path, rosbags):
    bag_dir = write_bag("s", mantle_states(2000), chunk_size=16 * 1024, max_file_size=64 * 1024)
    files = Bag(bag_dir).files
    last = files[-1]
    last.write_bytes(last.read_bytes()[: last.stat().st_size // 2])
    readable = [m.decode().velocity for m in Bag(bag_dir).messages()]
    assert 0 < len(readable) < 2000
    out = tmp_path / "recovered"
    info, reports = recover(bag_dir, out)
    assert [r.complete for r in reports] == [True] * (len(files) - 1) + [False]
    assert [f.message_count for f in info.files] == [r.messages for r in reports]
    assert sorted(p.name for p in out.glob("*.mcap")) == sorted(f.name for f in files)
    assert [m.velocity for m in rosbags(out)["/cephalopod/mantle/state"]] == pytest.approx(readable)
    assert unfinished(out) is None and unfinished(bag_dir) is not None  # the original untouched
    with pytest.raises(BagError, match="exists"):
        recover(bag_dir, out)


def test_not_a_bag_is_a_clear_error(tmp_path):
    with pytest.raises(BagError, match="does not exist"):
        Bag(tmp_path / "missing")
    (tmp_path / "empty").mkdir()
    with pytest.raises(BagError, match="not a bag: no metadata.yaml and no .mcap"):
        Bag(tmp_path / "empty")
    (tmp_path / "x.mcap").write_text("hello")
    with pytest.raises(BagError, match="not an MCAP file"):
        Bag(tmp_path / "x.mcap")
    (tmp_path / "k").mkdir()
    (tmp_path / "k" / "k_0.mcap").write_bytes(b"")
    with pytest.raises(BagError, match="every .mcap file is empty"):
        Bag(tmp_path / "k")


def test_unknown_topic_in_filter_names_the_topics(write_bag):
    bag = Bag(write_bag("f", mantle_states(5)))
    with pytest.raises(BagError, match=r"/nope.*not in bag.*/cephalopod/mantle/state"):
        list(bag.messages(["/nope"]))


def test_unwritable_output_is_an_error_at_start(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(BagWriteError, match="cannot create bag directory"):
        BagWriter(blocker / "bag")
    (tmp_path / "full").mkdir()
    (tmp_path / "full" / "x").write_text("")
    with pytest.raises(BagWriteError, match="exists and is not an empty directory"):
        BagWriter(tmp_path / "full")


FILL_SCRIPT = """
import resource, sys
from pathlib import Path
from cephalopod_logger.bag_writer import BagWriter, BagWriteError, WriterOptions
from std_msgs.msg import Float64
from rclpy.serialization import serialize_message
resource.setrlimit(resource.RLIMIT_FSIZE, (200_000, 200_000))  # a disk that fills at 200 kB
bag = BagWriter(Path(sys.argv[1]), WriterOptions(chunk_size=16 * 1024, compression="none"))
bag.add_topic("/x", "std_msgs/msg/Float64", [])
try:
    for k in range(1_000_000):
        bag.write("/x", serialize_message(Float64(data=float(k))), 10**18 + k, 10**18 + k)
except BagWriteError as exc:
    print("ERROR", exc)
bag.close()
"""


def test_failing_write_is_a_clear_error_and_keeps_the_written_chunks(tmp_path, rosbags):
    result = subprocess.run([sys.executable, "-c", FILL_SCRIPT, str(tmp_path / "bag")],
                            capture_output=True, text=True, timeout=60)
    assert "ERROR writing" in result.stdout and "File too large" in result.stdout, result
    bag = Bag(tmp_path / "bag")
    values = [m.decode().data for m in bag.messages()]
    assert len(values) > 1000
    assert values == [float(k) for k in range(len(values))]
    assert bag.info.custom_data[STATUS_KEY].startswith("write error")
    assert bag.info.message_count == len(values)
    recovered = tmp_path / "recovered"
    info, _ = recover(tmp_path / "bag", recovered)
    assert info.message_count == len(values) and unfinished(tmp_path / "bag") is not None
    assert [m.data for m in rosbags(recovered)["/x"]] == values
