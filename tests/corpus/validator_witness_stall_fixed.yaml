name: validator_witness_stall_fixed
doc: >-
  Regression (found by tests/test_differential.py, after validator_witness_stall.yaml): with the halving
  strategy only suggested, CP-SAT's automatic search still ran out of the validator's 10 s on this plan;
  followed as a fixed search it finds the witnesses (0, 3, 2), (0, 3, 2), (-1000, -996, 0), (0, 3, 2),
  (0, 4, 3), (0, 5, 4) in 0.01 s.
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
    - y1: 4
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
    doc: 'expect: 5'
    initial:
      x: zero..inf/std
      y: zero..y1/std
      z: zero..z1/std
    goal:
      y: y1..inf
    path:
      sometime:
      - x in [zero, zero]
    options:
      semantics: bratko
      quantitative: true
      horizon: 6
