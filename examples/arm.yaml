# The classic glTranslate/glRotate + glPushMatrix/glPopMatrix figure: a body that walks and
# turns, a head, and a two-part arm that waves.
animcli: 1
name: arm
fps: 30
units: degrees
channels:
  x:      {interp: cubic-in-out, keys: [[0, 0], [5, 10], [10, 0]]}
  y:      {interp: catmull-rom, keys: [[0, 0], [2.5, 1], [5, 0], [7.5, 1], [10, 0]]}
  theta1: {interp: pchip, keys: [[0, 0], [5, 20], [10, 0]]}
  theta2:
    interp: tcb
    extrapolate: cycle
    keys:
      - [0, -30]
      - {t: 2.5, v: 60, tension: 0.3}
      - [5, -30]
      - {t: 7.5, v: 60, bias: 0.5}
      - [10, -30]
  theta3: {interp: sine-in-out, keys: [[0, 0], [2.5, 90], [5, 10], [7.5, 90], [10, 0]]}
  head:
    interp: squad
    keys:
      - {t: 0, quat: [1, 0, 0, 0]}
      - {t: 2.5, euler: [30, 0, 10], order: ZYX}
      - {t: 5, axis: [0, 0, 1], angle: -30}
      - {t: 7.5, rpy: [0, 15, 20]}
      - {t: 10, quat: [1, 0, 0, 0]}
skeleton:
  body:
    translate: [x, y]
    rotate: theta1
    draw: [[-2.5, 0], [2.5, 0], [2.5, 7], [-2.5, 7], [-2.5, 0]]
    color: "#3366cc"
    children:
      head: {translate: [0, 7], draw: {circle: 1.5}, color: "#cc6633"}
      uarm:
        translate: [2.5, 5.5]
        rotate: theta2
        draw: [[0, 0], [0, -3.5]]
        color: "#2ca02c"
        children:
          larm: {translate: [0, -3.5], rotate: theta3, draw: [[0, 0], [0, -3]]}
render: {size: [480, 480], trail: larm}
