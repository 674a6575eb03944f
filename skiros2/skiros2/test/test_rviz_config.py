"""The shipped RViz configuration shows tf, the world-model interactive markers and the robot model."""

import os

import yaml

RVIZ = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "rviz", "skiros.rviz")


def displays():
    with open(RVIZ) as f:
        config = yaml.safe_load(f)
    return config, {d["Class"]: d for d in config["Visualization Manager"]["Displays"]}


def test_rviz_config_displays():
    config, by_class = displays()
    assert config["Visualization Manager"]["Global Options"]["Fixed Frame"] == "map"  # the scene's default frame
    assert by_class["rviz/TF"]["Enabled"] is True
    assert by_class["rviz/RobotModel"]["Robot Description"] == "robot_description"
    markers = by_class["rviz/InteractiveMarkers"]
    assert markers["Enabled"] is True
    assert markers["Update Topic"] == "/wm_markers/update"
    assert "rviz/Interact" in [t["Class"] for t in config["Visualization Manager"]["Tools"]]

