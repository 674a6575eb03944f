"""follow_pose_example.launch under roslaunch: follow_pose makes three poses, which the spatial reasoner publishes
as tf frames in "map"; on tf, the first pose turns around z on the unit circle, the second follows it and then goes
to the third, which stays put; the task ends in success; Ctrl-C stops everything cleanly."""

import itertools
import json
import math
import re

PREFIX = "skiros:TransformationPose"
ADDED = re.compile(r"pose_generator: Success \(\d+\) Added (skiros:TransformationPose-\d+) at (\[[^\]]*\])")


def test_pose2_follows_the_circling_pose_then_goes_to_pose3_on_tf(launch_example):
    example = launch_example("follow_pose_example.launch")
    tf = example.probe("tf", PREFIX)

    run = example.skill("follow_pose")
    assert run.returncode == 0, run.stdout + run.stderr + example.output()[-3000:]
    assert run.stdout.splitlines()[-1].endswith("Success"), run.stdout
    records = tf.records()

    # the generators say which pose is which: "Added skiros:TransformationPose-7 at [1.0, 1.0, 1.0]"
    added = {tuple(json.loads(at)): eid for eid, at in ADDED.findall(run.stdout)}
    assert set(added) == {(1.0, 0.0, 0.0), (1.0, 1.0, 1.0), (0.0, 2.0, 2.0)}, run.stdout
    pose, pose2, pose3 = added[(1.0, 0.0, 0.0)], added[(1.0, 1.0, 1.0)], added[(0.0, 2.0, 2.0)]

    tracks = {}                                          # frame -> [(t, xyz)], in the order published
    for r in records:
        assert r["parent"] == "map", r
        tracks.setdefault(r["frame"], []).append((r["t"], r["xyz"]))
    assert set(tracks) == {pose, pose2, pose3}, sorted(tracks)

    # Pose3 stays at (0, 2, 2)
    assert all(math.dist(xyz, [0.0, 2.0, 2.0]) < 1e-6 for _, xyz in tracks[pose3]), tracks[pose3]
    # Pose turns on the unit circle around z (in the plane z = 0), from (1, 0, 0), by more than half a radian
    circle = tracks[pose]
    assert all(abs(math.hypot(x, y) - 1.0) < 1e-3 and abs(z) < 1e-6 for _, (x, y, z) in circle), circle
    angles = [math.atan2(xyz[1], xyz[0]) for _, xyz in circle]
    assert abs(angles[0]) < 0.5 and abs(angles[-1] - angles[0]) > 0.5, angles
    # Pose2 (from (1, 1, 1), 1.41 m from Pose) comes close to the moving Pose, then ends next to Pose3
    follower = tracks[pose2]
    pose_at = dict(circle)                               # the reasoner sends all frames in one message: same t
    gaps = [math.dist(xyz, pose_at[t]) for t, xyz in follower if t in pose_at]
    assert gaps and min(gaps) < 0.3, gaps
    to_target = [math.dist(xyz, [0.0, 2.0, 2.0]) for _, xyz in follower]
    assert to_target[-1] < 0.25, to_target
    path = sum(math.dist(a[1], b[1]) for a, b in itertools.pairwise(follower))
    assert path > 2.0, path                              # it really travelled
    example.stop_cleanly()
