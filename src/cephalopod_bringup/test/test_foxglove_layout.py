"""The shipped Foxglove layout is the generator's output: the mantle in 3D, the plots and the diagnostics."""
from __future__ import annotations

import json
from pathlib import Path

from cephalopod_bringup.foxglove_layout import LAYOUT_FILE, layout_json

SHIPPED = Path(__file__).resolve().parents[1] / "config" / LAYOUT_FILE


def _panels(node: dict) -> list[dict]:
    if node.get("type") == "panel":
        return [node]
    return [p for item in node.get("items", []) for p in _panels(item["content"])]


def test_the_shipped_layout_is_the_generated_one():
    assert SHIPPED.read_text() == layout_json(), \
        "regenerate it: python -m cephalopod_bringup.foxglove_layout"


def test_the_layout_shows_the_mantle_the_plots_and_the_diagnostics():
    panels = _panels(json.loads(SHIPPED.read_text())["content"])
    by_type: dict[str, list[dict]] = {}
    for panel in panels:
        by_type.setdefault(panel["panelType"], []).append(panel["config"])
    (three_d,) = by_type["ThreeDee"]
    assert three_d["topics"]["/cephalopod/mantle/marker"]["visible"] is True
    assert three_d["followTf"] == three_d["fixedFrame"] == "base_link"   # the marker's frame: no /tf needed
    paths = [p["value"] for plot in by_type["Plot"] for p in plot["paths"]]
    assert paths == ["/cephalopod/velocity.twist.linear.x", "/cephalopod/mantle/state.volume",
                     "/cephalopod/mantle/state.cable_tension", "/cephalopod/motor/state.current"]
    (diagnostics,) = by_type["DiagnosticsSummary"]
    assert diagnostics["topicToRender"] == "/diagnostics"


def test_the_plotted_fields_exist_in_the_messages():
    msg_dir = Path(__file__).resolve().parents[2] / "cephalopod_msgs" / "msg"
    fields = {line.split()[1] for name in ("MantleState", "MotorState")
              for line in (msg_dir / f"{name}.msg").read_text().splitlines()
              if line.strip() and not line.startswith("#") and len(line.split()) > 1}
    assert {"volume", "cable_tension", "current"} <= fields
