# Use cases A and B (pick_place_sim.launch): a mobile Panda, workstation A with a tray holding a red cube, and
# workstation B with the target tray and a safe tray (where things go when the robot is stopped, or when
# placing fails). The world model's scene owl/sim/pick_place_scene.turtle describes the same things (the tests
# check that they agree). Poses: see skiros2_examples/sim/core/world.py.
robots:
  - name: mobile_panda
    start: {x: 0.0, y: 0.0, yaw: 0.0}
workstations:
  - name: workstation_a
    model: table
    pose: {x: 0.0, y: 1.3}
    approach: {x: -0.3, y: 0.45, yaw: 1.5708}
    containers:
      - name: tray_a
        model: tray
        pose: {x: -0.3, y: -0.25}
        objects:
          - name: cube_red
            model: cube
            pose: {x: 0.02, y: -0.01, yaw: 0.3}
            color: [0.85, 0.1, 0.1, 1.0]
  - name: workstation_b
    model: table
    pose: {x: 0.0, y: -1.3}
    approach: {x: -0.3, y: -0.45, yaw: -1.5708}
    containers:
      - name: tray_b
        model: tray
        pose: {x: -0.3, y: 0.25}
      - name: safe_tray
        model: tray
        pose: {x: 0.05, y: 0.25}
        safe: true
obstacles:
  # Use case B: a board over tray_b, in the way of the placing motion; off unless the launch enables it.
  - name: board
    size: [0.3, 0.3, 0.02]
    pose: {x: -0.3, y: -1.05, z: 0.71}
    color: [0.55, 0.4, 0.25, 1.0]
    enabled: false
