# A three-link robot arm in 3D: a turning base, shoulder and elbow hinges, a wrist keyed as
# orientations. Rotation channels, inline axis-angle and Euler rotations bound to scalar channels.
animcli: 1
name: robot
fps: 30
channels:
  base:
    interp: spline
    keys:
      - {t: 0, axis: [0, 0, 1], angle: 0}
      - {t: 2, axis: [0, 0, 1], angle: 120}
      - {t: 4, axis: [0, 0, 1], angle: -60}
      - {t: 6, axis: [0, 0, 1], angle: 0}
  shoulder: {interp: natural, keys: [[0, 20], [2, 60], [4, 10], [6, 20]]}
  elbow: {interp: pchip, keys: [[0, 30], [1.5, 90], [3, 20], [4.5, 100], [6, 30]]}
  wrist:
    interp: squad
    keys:
      - {t: 0, euler: [0, 0, 0]}
      - {t: 3, euler: [90, 30, 0], order: ZYX}
      - {t: 6, euler: [0, 0, 0]}
skeleton:
  base:
    rotate: base
    draw: {box: [2, 2, 0.5], at: [0, 0, 0.25]}
    color: "#666666"
    children:
      upper:
        translate: [0, 0, 0.5]
        rotate: {axis: [0, 1, 0], angle: shoulder}
        draw: {box: [0.5, 0.5, 3], at: [0, 0, 1.5]}
        color: "#1f77b4"
        children:
          fore:
            translate: [0, 0, 3]
            rotate: {euler: [0, elbow, 0], order: XYZ}
            draw: {box: [0.4, 0.4, 2.5], at: [0, 0, 1.25]}
            color: "#ff7f0e"
            children:
              hand:
                translate: [0, 0, 2.5]
                rotate: wrist
                draw: [[[0, 0, 0], [0.5, 0, 0.6]], [[0, 0, 0], [-0.5, 0, 0.6]]]
                color: "#2ca02c"
render: {camera: [30, 20], trail: hand, size: [480, 480]}
