# A pendulum: one joint turned by one angle. The keys are written in the columnar form
# (one list per field), the form long channels use; `tilt` shows it for a rotation channel.
name: pendulum
fps: 30
end: 4
channels:
  swing:
    interp: sine-in-out
    extrapolate: pingpong
    keys: {t: [0, 1], v: [-40, 40]}
  tilt:
    type: rotation
    interp: squad
    keys:
      t: [0, 1, 2]
      euler: [[0, 0, 0], [0, 20, 10], [0, 0, 0]]
      order: ZYX
skeleton:
  pivot:
    rotate: swing
    draw: [[0, 0], [0, -5]]
    children:
      bob: {translate: [0, -5], draw: {circle: 0.6}, color: "#cc5533"}
render: {size: [320, 320]}
