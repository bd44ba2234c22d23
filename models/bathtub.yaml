name: bathtub
doc: >
  A bath with a constant inflow and a drain, and an overflow region above the top of the tub.
  The amount of water grows with the net flow (inflow minus outflow); the level and the pressure at
  the drain rise with the amount. Filling from empty, QSIM predicts three behaviours: the level
  settles below the top, settles exactly at the top, or passes the top and settles in the overflow
  region.
parameters:
  capacity: {default: 100 l, doc: volume of water the tub holds up to its top}
  tub_height: {default: 50 cm}
  inflow_rate: {default: 2 l/s}
quantities:
  amount:
    landmarks: [zero: 0, full: capacity, inf]
    unit: l
    resolution: 0.1 l
  level:
    landmarks: [zero: 0, top: tub_height, inf]
    unit: cm
    resolution: 1 mm
  outflow:
    landmarks: [zero: 0, inf]
    unit: l/s
    resolution: 0.01 l/s
  inflow:
    landmarks: [zero: 0, if: inflow_rate, inf]
    unit: l/s
    resolution: 0.01 l/s
  netflow:
    landmarks: [minf, zero: 0, inf]
    unit: l/s
    resolution: 0.01 l/s
rules:
  - name: water
    doc: the level and the drain's outflow rise with the amount; the amount changes with the net flow
    constraints:
      - M+(amount, level): [[zero, zero], [full, top]]
      - M+(amount, outflow): [[zero, zero]]
      - sum(netflow, outflow, inflow)
      - deriv(amount, netflow)
      - constant(inflow)
scenarios:
  fill:
    doc: fill the empty tub until the level is steady at the top
    initial: {amount: zero, inflow: if/std}
    goal: {level: top/std}
    options: {quantitative: false}
  fill_to_top:
    doc: the same with the numeric layer on (the witness check has to find consistent values)
    initial: {amount: zero, inflow: if/std}
    goal: {level: top/std}
default_scenario: fill
