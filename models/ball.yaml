name: ball
doc: >
  A ball thrown straight up from the ground under constant gravity, without air resistance. The
  height changes with the velocity and the velocity with the (constant, negative) acceleration.
  QSIM predicts a single behaviour: the ball rises while slowing down, stops at the top of its flight
  (velocity zero, height steady for an instant), then falls faster and faster until it is back at the
  ground, still moving down. The ground is the lowest height modelled, so the behaviour ends there
  (there is no bounce). Nothing in the model relates the landing speed to the launch speed (no energy
  constraint), so the velocity landmarks only mark the launch speed.
parameters:
  gravity: {default: 9.81 m/s**2, doc: magnitude of the gravitational acceleration}
  launch_speed: {default: 10 m/s, doc: upward speed at which the ball leaves the ground}
quantities:
  y:
    doc: height of the ball above the ground
    landmarks: [zero: 0, inf]
    unit: m
    resolution: 1 cm
  v:
    doc: vertical velocity, positive upwards
    landmarks: [minf, zero: 0, v0: launch_speed, inf]
    unit: m/s
    resolution: 0.01 m/s
  a:
    doc: vertical acceleration, minus the gravitational acceleration throughout
    landmarks: [minf, g: -gravity, zero: 0, inf]
    unit: m/s**2
    resolution: 0.01 m/s**2
rules:
  - name: flight
    doc: free flight under gravity, y' = v and v' = a with a constant at -g
    constraints:
      - deriv(y, v)
      - deriv(v, a)
      - constant(a, g)
scenarios:
  throw:
    doc: thrown up from the ground at the launch speed; the goal is being back at the ground, falling
    initial: {y: zero/inc, v: v0/dec, a: g/std}
    goal: {y: zero/dec}
    options: {quantitative: false}
  to_top:
    doc: the same throw, up to the top of the flight (velocity zero)
    initial: {y: zero/inc, v: v0/dec, a: g/std}
    goal: {v: zero}
    options: {quantitative: false}
  throw_numeric:
    doc: the throw back to the ground with the numeric layer on
    initial: {y: zero/inc, v: v0/dec, a: g/std}
    goal: {y: zero/dec}
    options: {quantitative: true}
default_scenario: throw
