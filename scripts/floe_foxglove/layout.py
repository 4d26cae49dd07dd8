"""The Foxglove layout of a floe run (config/foxglove/floe.json), built with
the Foxglove SDK's layout classes (foxglove.layouts). Left: the 3-D scene,
following the vehicle in the ENU-like frame "world" (ice above, the box, the
ridges, the samples coloured by Chla, the GP slice and hotspot cells, the LTP
plan in green, the STP plan in orange, the vehicle and its reference pose).
Right, top to bottom: depth and ice clearance (m), Chla samples (mg/m^3),
planner solve times (s), the mission events.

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


def main(argv=None):
    p = argparse.ArgumentParser(description="write the floe Foxglove layout")
    p.add_argument("--out", default=DEFAULT_OUT)
    p.add_argument("--check", action="store_true")
    a = p.parse_args(argv)
    text = json.dumps(json.loads(layout().to_json()), indent=1) + "\n"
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
