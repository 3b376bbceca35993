# A camera flying a closed loop through a scene. The path is a periodic natural spline; the
# camera's frame is rotation-minimising (rmf): it follows the turns without twisting about the
# direction of travel, and the leftover twist of the loop is spread evenly so the loop closes.
name: flythrough
fps: 24
end: 8
channels:
  loop:
    type: path
    points: [[0, 0, 1], [4, 1, 2], [6, 5, 3], [3, 8, 2], [-1, 6, 1.5], [-2, 3, 2.5]]
    interp: natural
    closed: true
    timing:
      keys: [[0, 0], [8, 1]]       # once round the loop in 8 s, at constant speed
    orient: rmf
    forward: x                     # the camera body looks along its x axis
    up: [0, 0, 1]
skeleton:
  camera:
    translate: loop
    rotate: loop
    draw:
      - {box: [0.9, 0.5, 0.4]}
      - [[0.45, 0, 0], [1.3, 0, 0]]   # where it looks
    color: "#b5522f"
  pillar:
    translate: [2, 4, 0]
    draw: [{box: [0.6, 0.6, 3], at: [0, 0, 1.5]}]
    color: "#888888"
render: {size: [400, 400], camera: [35, 30]}
