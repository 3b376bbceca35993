# A cart on a hilly track: the route is a path through points, and how fast the cart travels
# along it is a separate timing channel, eased in and out. The speed does not depend on how the
# points happen to be spaced: the timing is a fraction of the track's arc length.
name: cart
fps: 30
end: 6
channels:
  track:
    type: path
    points: [[0, 0], [2, 1.2], [3.5, 0.4], [5, 1.8], [7, 0.6], [9, 1.0]]
    interp: catmull-rom            # centripetal (alpha 0.5): no loops or cusps between close points
    timing:
      keys: [[0, 0], [6, 1]]       # [t, u]: u is the fraction of the length travelled
      interp: sine-in-out          # start slowly, roll fastest in the middle, stop gently
    orient: tangent                # the cart's x axis follows the track
  wheel:                           # the wheels' spin, in degrees
    interp: sine-in-out
    keys: [[0, 0], [6, -1440]]
skeleton:
  cart:
    translate: track
    rotate: track                  # in 2D: the heading angle of the track
    draw:
      - {box: [1.2, 0.5], at: [0, 0.45]}
    color: "#2f6db5"
    children:
      rear:
        translate: [-0.4, 0.15]
        rotate: wheel
        draw: [{circle: 0.15}, [[0, 0], [0.15, 0]]]
        color: "#333333"
      front:
        translate: [0.4, 0.15]
        rotate: wheel
        draw: [{circle: 0.15}, [[0, 0], [0.15, 0]]]
        color: "#333333"
render: {size: [480, 240], view: [-1, 10, -1, 3]}
