name: relaxation_sum_pair
doc: >-
  x + z = y and y + z = x force z to about 0 on the witness grid (|2z| <= 4), so z can never reach a = 5.
  The explicit engine's boxes cannot see it (x and y are unbounded, so bounds consistency narrows
  nothing) and plan z: zero -> zero..a -> a in 2 transitions; CP-SAT, checking witnesses exactly, finds
  no plan. A legal gap: the box check is a relaxation.
quantities:
  x: {landmarks: [minf, inf]}
  y: {landmarks: [minf, inf]}
  z: {landmarks: [zero: 0, a: 5]}
rules:
- name: both
  when: 'true'
  constraints:
  - sum(x, z, y)
  - sum(y, z, x)
scenarios:
  reach_a:
    doc: 'expect: none'
    initial: {z: zero/std}
    goal: {z: a}
    options: {semantics: bratko, quantitative: true, horizon: 4}
  reach_a_kuipers:
    doc: 'expect: none'
    initial: {z: zero/std}
    goal: {z: a}
    options: {semantics: kuipers, quantitative: true, horizon: 4}
  inside:
    doc: 'expect: 2'
    initial: {z: zero/std}
    goal: {z: zero..a/std}
    options: {semantics: bratko, quantitative: true, horizon: 4}
