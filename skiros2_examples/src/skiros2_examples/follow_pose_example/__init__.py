"""The follow pose example: poses in the world model, moved by skills and followed by others, seen on tf.

``pose_generator`` adds a ``skiros:TransformationPose`` element (the spatial reasoner publishes it as a tf frame);
``pose_circle_mover`` turns a pose around an axis until it is preempted; ``pose_follower_one/two/three_axis`` move
``Pose2`` a quarter of the way towards ``Pose`` each tick, on one, two or three axes, until it is close;
``follow_pose`` composes them. Launch: ``follow_pose_example.launch``.
"""
