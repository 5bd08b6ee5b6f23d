"""The shipped Foxglove layout (``config/foxglove_layout.json``), built with the SDK's layout types.

    python -m cephalopod_bringup.foxglove_layout [--namespace /cephalopod] [-o FILE]

A 3D panel with ``mantle/marker`` in its frame ``base_link`` (it moves with the
vehicle; with /tf, ``odom`` -> ``base_link``, the display frame can also be ``odom``), plots of
velocity, volume, cable tension and motor current, and the diagnostics. The
same layout serves a bag (MCAP, ros2msg schemas) and the live view of
``foxglove_live``. A test checks that the shipped file is this module's output.
"""
from __future__ import annotations

import argparse
import json
import sys
from collections.abc import Sequence
from pathlib import Path

import foxglove.layouts as fl

from cephalopod_common.topics import DEFAULT_NAMESPACE, resolve

LAYOUT_FILE = "foxglove_layout.json"
SOURCE_CONFIG = Path(__file__).resolve().parent.parent / "config"   # the committed layout is regenerated there
# (title, y axis, message path relative to the namespace)
PLOTS = (
    ("velocity", "V (m/s)", "velocity.twist.linear.x"),
    ("mantle volume", "U (m^3)", "mantle/state.volume"),
    ("cable tension", "F (N)", "mantle/state.cable_tension"),
    ("motor current", "I (A)", "motor/state.current"),
)


def _plot(title: str, ylabel: str, path: str, namespace: str) -> fl.PlotPanel:
    topic, field = path.split(".", 1)
    series = fl.PlotSeries(value=f"{resolve(topic, namespace)}.{field}", label=title,
                           timestamp_method="headerStamp")
    return fl.PlotPanel(title=title, config=fl.PlotConfig(paths=[series], y_axis_label=ylabel))


def layout(namespace: str = DEFAULT_NAMESPACE) -> fl.Layout:
    """The layout for the topics under ``namespace``."""
    three_d = fl.ThreeDeePanel(title="mantle", config=fl.ThreeDeeConfig(
        follow_tf="base_link", fixed_frame="base_link", follow_mode="follow-position",
        topics={resolve("mantle/marker", namespace): fl.BaseRendererRosMarkerTopicSettings(visible=True)}))
    plots = fl.SplitContainer(direction="column", items=[
        fl.SplitItem(content=_plot(*plot, namespace)) for plot in PLOTS])
    diagnostics = fl.DiagnosticsSummaryPanel(title="diagnostics", config=fl.DiagnosticsSummaryConfig(
        topic_to_render="/diagnostics", sort_by_level=True))
    left = fl.SplitContainer(direction="column", items=[fl.SplitItem(proportion=2, content=three_d),
                                                        fl.SplitItem(proportion=1, content=diagnostics)])
    return fl.Layout(content=fl.SplitContainer(direction="row", items=[
        fl.SplitItem(proportion=3, content=left), fl.SplitItem(proportion=2, content=plots)]))


def layout_json(namespace: str = DEFAULT_NAMESPACE) -> str:
    """The layout as the shipped file's text (indented JSON)."""
    return json.dumps(json.loads(layout(namespace).to_json()), indent=2) + "\n"


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="foxglove_layout", description=__doc__.splitlines()[0])
    parser.add_argument("--namespace", default=DEFAULT_NAMESPACE)
    parser.add_argument("-o", "--output", type=Path, default=SOURCE_CONFIG / LAYOUT_FILE)
    args = parser.parse_args(argv)
    args.output.write_text(layout_json(args.namespace))
    print(f"foxglove_layout: {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
