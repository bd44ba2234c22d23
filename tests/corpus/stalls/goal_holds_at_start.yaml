name: goal_holds_at_start
doc: 'Stall (differential soak): horizon 0 and a goal (x decreasing) that the initial
  state can meet, so the answer is a plan of length 0, and witnesses exist near zero.
  CP-SAT crept up from x = -10^6 one value per conflict: 4.3 s; the explicit engine
  answers in 1 ms.'
parameters: {}
quantities:
  x:
    landmarks:
    - minf
    - zero
    - inf
    unit: '1'
  y:
    landmarks:
    - minf
    - y0: -2
    - zero
    unit: '1'
  z:
    landmarks:
    - z0: -5
    - z1: -3
    - zero: 0
    - inf
    unit: '1'
rules:
- name: r0
  when: x in [zero, inf)
  constraints:
  - function(x, y):
      points:
      - - minf
        - zero
      - - zero
        - zero
      - - inf
        - zero
  - require: x > zero
- name: r1
  when: 'true'
  constraints:
  - sum(z, x, y)
  - mult(x, z, y)
scenarios:
  bratko:
    doc: 'expect: 0'
    initial: {}
    goal:
      x: /dec
    options:
      semantics: bratko
      quantitative: true
      horizon: 0
  kuipers:
    doc: 'expect: 0'
    initial: {}
    goal:
      x: /dec
    options:
      semantics: kuipers
      quantitative: true
      horizon: 0
