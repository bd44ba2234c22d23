name: initial_witnesses_creep
doc: 'Stall (differential soak): horizon 0, so only the initial state''s consistency
  is asked. No state at the goal, so the engine checks the initial state with a horizon-0
  model; x and z have no known landmark value (witnesses in +-10^6), and mult(y, x,
  z) with sum(y, z, x) hold only for small x. CP-SAT tried x at its lower bound and
  refuted one value per conflict: 28.9 s (86,663 conflicts, a new integer literal
  each), and the check had no time limit. The explicit engine: 1 ms.'
parameters: {}
quantities:
  x:
    landmarks:
    - minf
    - x0
    - zero
    unit: '1'
    control: true
  y:
    landmarks:
    - y0: -2
    - zero: 0
    - y2: 3
    unit: '1'
  z:
    landmarks:
    - z0
    - zero
    - inf
    unit: '1'
rules:
- name: r0
  when: 'true'
  constraints:
  - sum(y, z, x)
  - mult(y, x, z)
- name: r1
  when: 'true'
  constraints:
  - M+(x, y)
forbidden:
- name: region
  when: (y in [y0, y0]) and (y in (zero, y2])
scenarios:
  bratko:
    doc: 'expect: none'
    initial:
      x: x0/dec
      z: '[zero, inf]'
    goal:
      y: y0..zero/inc
    options:
      semantics: bratko
      quantitative: true
      horizon: 0
  kuipers:
    doc: 'expect: none'
    initial:
      x: x0/dec
      z: '[zero, inf]'
    goal:
      y: y0..zero/inc
    options:
      semantics: kuipers
      quantitative: true
      horizon: 0
