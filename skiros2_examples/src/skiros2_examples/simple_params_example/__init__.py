"""The simple params example: parameters produced and consumed by two skills through the blackboard.

``trajectory_generator`` (description ``TrajectoryGenerator``) plans fake trajectories in a worker thread and
adds each to its ``Trajectory`` parameter; ``trajectory_consumer`` (``TrajectoryConsumer``), running in parallel
under ``trajectory_coordinator`` (``TrajectoryCoordinator``, a ParallelFf), takes them off the shared blackboard
value one per tick, oldest first, until ``Shutdown`` is true. Launch: ``simple_params_example.launch``.
"""
