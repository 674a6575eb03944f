# Two robots on one world model and one simulation (two_robots_sim.launch): mobile_panda works at workstations
# A and B (the cube_red from tray_a to tray_b), mobile_panda_2 at workstations C and D, 2.5 m further along x
# (the cube_blue from tray_c to tray_d), at the same time. The world model's scene is
# owl/sim/two_robots_scene.turtle (world_to_scene two_robots.yaml).
robots:
  - name: mobile_panda
    start: {x: 0.0, y: 0.0, yaw: 0.0}
  - name: mobile_panda_2
    start: {x: 2.5, y: 0.0, yaw: 0.0}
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
  - name: workstation_c
    model: table
    pose: {x: 2.5, y: 1.3}
    approach: {x: 2.2, y: 0.45, yaw: 1.5708}
    containers:
      - name: tray_c
        model: tray
        pose: {x: -0.3, y: -0.25}
        objects:
          - name: cube_blue
            model: cube
            pose: {x: -0.01, y: 0.02, yaw: -0.4}
            color: [0.1, 0.25, 0.85, 1.0]
  - name: workstation_d
    model: table
    pose: {x: 2.5, y: -1.3}
    approach: {x: 2.2, y: -0.45, yaw: -1.5708}
    containers:
      - name: tray_d
        model: tray
        pose: {x: -0.3, y: 0.25}
      - name: safe_tray_2
        model: tray
        pose: {x: 0.05, y: 0.25}
        safe: true
