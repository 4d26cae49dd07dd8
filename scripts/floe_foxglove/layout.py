"""The Foxglove layout of a floe run (config/foxglove/floe.json). The panels
are described with the Foxglove SDK's layout classes (foxglove.layouts) and
written in the format the Foxglove app exports and imports (Layout -> Import
from file): `configById` (panel "Type!id" -> its config) and the `layout`
tree of binary splits. Left: the 3-D scene, following the vehicle in the
ENU-like frame "world" (ice above, the box, the samples coloured by Chla, the
GP slice and hotspot cells, the LTP plan in green, the STP plan in orange, the
tracked reference). Right, top to bottom: depth and ice clearance (m), Chla
samples (mg/m^3), planner solve times (s), the mission events.

usage: python3 layout.py [--out config/foxglove/floe.json] [--check]
--check: exit 1 when the file differs from what this script writes."""
import argparse
import json
import os
import sys

try:
    import foxglove.layouts as fl
except ImportError as e:
    print(f"layout: {e} (run scripts/setup)", file=sys.stderr)
    sys.exit(2)

DEFAULT_OUT = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "config", "foxglove", "floe.json")


def plot(title, series, y_label):
    return fl.PlotPanel(title=title, config=fl.PlotConfig(
        paths=[fl.PlotSeries(value=v, label=label, timestamp_method="receiveTime") for v, label in series],
        y_axis_label=y_label, show_legend=True, legend_display="top", x_axis_val="timestamp"))


def layout():
    scene = fl.ThreeDeePanel(title="Mission (NED data shown z up)", config=fl.ThreeDeeConfig(
        follow_tf="vehicle", fixed_frame="world", follow_mode="follow-position",
        # 80 m from the vehicle, 60 deg from the vertical: the canopy, the plans and the samples around it.
        camera_state=fl.ThreeDeeCameraState(perspective=True, distance=80.0, phi=60.0, theta_offset=45.0,
                                            fovy=45.0, near=0.5, far=5000.0),
        topics={
            "/scene/world": fl.BaseRendererSceneUpdateTopicSettings(visible=True),
            "/scene/samples": fl.BaseRendererSceneUpdateTopicSettings(visible=True),
            "/scene/gp_map": fl.BaseRendererSceneUpdateTopicSettings(visible=True),
            "/scene/ridges": fl.BaseRendererSceneUpdateTopicSettings(visible=False),
            "/scene/events": fl.BaseRendererSceneUpdateTopicSettings(visible=True),
            "/plan/ltp": fl.BaseRendererPosesTopicSettings(visible=True, type="line", line_width=0.4,
                                                           gradient=("#30c030ff", "#30c03040")),
            "/plan/stp": fl.BaseRendererPosesTopicSettings(visible=True, type="line", line_width=0.3,
                                                           gradient=("#ff8c00ff", "#ff8c0060")),
            "/vehicle/pose": fl.BaseRendererPoseTopicSettings(visible=False),
            "/reference/pose": fl.BaseRendererPoseTopicSettings(visible=True, type="axis", axis_scale=1.5),
        }))
    depth = plot("Depth and ice clearance", [
        ("/VEHICLE_TRUTH.eta[2]", "depth z (m)"),
        ("/PLANNER_REFERENCE.position[2]", "reference depth (m)"),
        ("/SAFETY_STATUS.clearance", "ice clearance (m)"),
        ("/SAFETY_STATUS.min_clearance_required", "minimum clearance (m)"),
        ("/ICE_ALTITUDE.altitude", "DVL ice altitude (m)"),
    ], "m")
    chla = plot("Chla samples", [("/CHLA_SAMPLE.value", "Chla (mg/m^3)")], "mg/m^3")
    solve = plot("Planner solve times", [("/LTP_PLAN.solve_time_s", "LTP (s)"),
                                         ("/STP_PLAN.solve_time_s", "STP (s)")], "s")
    events = fl.LogPanel(title="Mission events", config=fl.LogConfig(topic_to_render="/events"))
    right = fl.SplitContainer(direction="column", items=[
        fl.SplitItem(proportion=3, content=depth), fl.SplitItem(proportion=2, content=chla),
        fl.SplitItem(proportion=2, content=solve), fl.SplitItem(proportion=2, content=events)])
    return fl.Layout(content=fl.SplitContainer(direction="row", items=[
        fl.SplitItem(proportion=3, content=scene), fl.SplitItem(proportion=2, content=right)]))


# The SDK's panel types under the names the app's layout files use.
_APP_PANEL = {"ThreeDee": "3D", "Plot": "Plot", "Log": "RosOut"}


def app_layout(sdk_layout):
    """The app's layout format from the SDK's layout JSON (n-ary splits with
    proportions become nested binary splits with percentages)."""
    config_by_id, count = {}, {}

    def convert(node):
        if node["type"] == "panel":
            kind = _APP_PANEL[node["panelType"]]
            count[kind] = count.get(kind, 0) + 1
            pid = f"{kind}!floe{count[kind]}"
            cfg = dict(node.get("config") or {})
            if node.get("title"):
                cfg["foxglovePanelTitle"] = node["title"]
            config_by_id[pid] = cfg
            return pid
        if node["type"] != "split":
            raise ValueError(f"layout: container {node['type']} has no app form here")
        items = node["items"]
        if len(items) == 1:
            return convert(items[0]["content"])
        first, rest = items[0], items[1:]
        total = sum(i["proportion"] for i in items)
        head = convert(first["content"])
        tail = convert({"type": "split", "direction": node["direction"], "items": rest})
        return {"first": head, "second": tail, "direction": node["direction"],
                "splitPercentage": round(100.0 * first["proportion"] / total, 3)}

    tree = convert(sdk_layout["content"])
    return {"configById": config_by_id, "globalVariables": sdk_layout.get("variables") or {}, "userNodes": {},
            "playbackConfig": {"speed": 1}, "layout": tree}


def main(argv=None):
    p = argparse.ArgumentParser(description="write the floe Foxglove layout")
    p.add_argument("--out", default=DEFAULT_OUT)
    p.add_argument("--check", action="store_true")
    a = p.parse_args(argv)
    text = json.dumps(app_layout(json.loads(layout().to_json())), indent=1) + "\n"
    if a.check:
        with open(a.out, encoding="utf-8") as f:
            if f.read() != text:
                print(f"layout: {a.out} differs from scripts/floe_foxglove/layout.py (run it)", file=sys.stderr)
                return 1
        return 0
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out, "w", encoding="utf-8") as f:
        f.write(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
