name: validator_mult_product_bound
doc: >-
  Regression (found by tests/test_differential.py): the validator's own witness search
  (witness_search.py) read a mult operand's upper bound as proto.domain[-1], which the ortools 9.15
  Python proto wrapper answers with 0 (the defect mult_caps_witnesses.yaml records for the engine), so
  the product's variable could not be positive; it reported "no witness values" for the explicit
  engine's plan, whose witnesses (1, 8, 3), (1, 4, 2), (1, -2, 1), (0, -2, 0) pass the exact check.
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
    - zero
    - z1: 2
    - z2: 6
    unit: '1'
rules:
- name: r0
  when: x != zero
  constraints:
  - M+(x, y)
  - mult(z, x, y):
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
      z: z1..z2/dec
    goal:
      y: zero
    path:
      sometime:
      - x in [zero, zero]
    options:
      semantics: bratko
      quantitative: true
      horizon: 6

