# The same five orientations interpolated two ways: slerp turns at constant speed but jerks at
# every key; squad passes through the same keys smoothly. Render it, or plot it with
#   animcli plot examples/tumble.yaml -o tumble.png --compare slerp,squad,spline --velocity --sphere
animcli: 1
name: tumble
fps: 30
channels:
  slerp:
    interp: slerp
    keys: &keys
      - {t: 0, quat: [1, 0, 0, 0]}
      - {t: 1, euler: [90, 0, 0], order: ZYX}
      - {t: 2, axis: [1, 1, 0], angle: 150}
      - {t: 3.5, rotvec: [0, 0, -120]}
      - {t: 4, rpy: [0, 45, 0]}
  squad:
    interp: squad
    keys: *keys
