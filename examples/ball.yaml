# A bouncing ball, the first exercise of every animation course: slow at the top, fast at the
# bottom (ease out going up, ease in coming down), squashed on contact and stretched in flight.
# The ball scales about its lowest point, so it stays on the ground while it squashes.
name: ball
fps: 30
end: 2
channels:
  height:
    extrapolate: cycle
    keys:
      - {t: 0, v: 0, interp: quad-out}     # leaving the ground: slowing down
      - {t: 0.5, v: 3, interp: quad-in}    # the top, then falling faster and faster
      - [1, 0]
  squash:                                # [width, height] of the ball
    extrapolate: cycle
    interp: pchip                        # smooth, and never past its keys
    keys: [[0, [1.35, 0.7]], [0.08, [0.85, 1.2]], [0.5, [1, 1]], [0.92, [0.85, 1.2]], [1, [1.35, 0.7]]]
skeleton:
  ground: {draw: [[-2, 0], [2, 0]], color: "#555555"}
  ball:
    translate: [0, height]
    scale: squash
    draw: [{polyline: [[0.5, 0.5], [0.4755, 0.6545], [0.4045, 0.7939], [0.2939, 0.9045], [0.1545, 0.9755], [0, 1], [-0.1545, 0.9755], [-0.2939, 0.9045], [-0.4045, 0.7939], [-0.4755, 0.6545], [-0.5, 0.5], [-0.4755, 0.3455], [-0.4045, 0.2061], [-0.2939, 0.0955], [-0.1545, 0.0245], [-0, 0], [0.1545, 0.0245], [0.2939, 0.0955], [0.4045, 0.2061], [0.4755, 0.3455], [0.5, 0.5]], fill: "#e4572e"}]
    color: "#a33a1c"
render: {size: [240, 320], view: [-2, 2, -0.2, 3.8]}
