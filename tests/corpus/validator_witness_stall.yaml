name: validator_witness_stall
doc: >-
  Regression (found by tests/test_differential.py): the validator's own witness search (witness_search.py)
  ran into its 10 s limit on the explicit engine's plan (49,409 conflicts, CP-SAT's default of trying each
  open integer at its lower bound, through 10^6-unit domains) and reported "no witness values", whose
  witnesses (0, 1001, 1000), (-1000, 2, 1), (-1000, 1, 1), (-1000, 0, 0) pass the exact check. The search now
  halves the domains, the mult operands' magnitudes first (0.01 s), and a search that runs out of time
  is reported as undecided, never as "no witnesses".
parameters: {}
quantities:
  x:
    landmarks:
    - zero
    - inf
    unit: '1'
  y:
    landmarks:
    - zero
    - y1: 2
    - inf
    unit: '1'
  z:
    landmarks:
    - zero: 0
    - z1
    - z2
    unit: '1'
rules:
- name: r0
  when: x != zero
  constraints:
  - M+(x, y)
  - mult(x, z, y):
    - - zero
      - zero
      - zero
- name: r1
  when: x in [zero, zero]
  constraints:
  - M+(x, y):
    - - zero
      - zero
- name: r2
  when: 'true'
  constraints:
  - M+(x, y):
    - - zero
      - zero
  - M+(z, y):
    - - zero
      - zero
forbidden:
- name: region
  when: (x in [zero, zero]) and (x in [inf, inf])
scenarios:
  s:
    doc: 'expect: 3'
    initial:
      x: zero..inf/dec
      y: y1..inf/dec
      z: zero..z1/dec
    goal:
      y: zero
    path:
      sometime:
      - x in [zero, zero]
    options:
      semantics: bratko
      quantitative: true
      horizon: 6

