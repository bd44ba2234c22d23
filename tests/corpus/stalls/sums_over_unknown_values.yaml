name: sums_over_unknown_values
doc: 'Stall (differential soak), without any mult: y and z have no known landmark
  value, so their witnesses range over +-10^6 and the sum and minus forms refute one
  lower bound per conflict. The 2-transition plan took more than 20 s (TIMEOUT at
  20 s).'
parameters: {}
quantities:
  x:
    landmarks:
    - zero: 0
    - x1
    unit: '1'
  y:
    landmarks:
    - y0
    - y1
    unit: '1'
  z:
    landmarks:
    - zero
    - inf
    unit: '1'
rules:
- name: r0
  when: x > x1
  constraints:
  - minus(z, y)
- name: r1
  when: not ((dir(y) in {std}) or (z in [inf, inf]))
  constraints:
  - deriv(x, z)
  - M+(y, x)
- name: r2
  when: ((y >= y1) and (x > x1)) or (dir(z) != dec)
  constraints:
  - sum(z, x, y)
  - sum(z, y, x):
    - - zero
      - y1
      - zero
forbidden:
- name: region
  when: (not (dir(x) != dec)) and (y in [y0, y0])
scenarios:
  bratko:
    doc: 'expect: 1'
    initial:
      x: zero..x1/inc
      y: y0..y1/inc
      z: /dec
    goal:
      y: y0..y1/std
      x: zero..x1/std
    path:
      sometime:
      - (dir(x) = inc) or (true)
    options:
      semantics: bratko
      quantitative: true
      horizon: 6
  kuipers:
    doc: 'expect: 2'
    initial:
      x: zero..x1/inc
      y: y0..y1/inc
      z: /dec
    goal:
      y: y0..y1/std
      x: zero..x1/std
    path:
      sometime:
      - (dir(x) = inc) or (true)
    options:
      semantics: kuipers
      quantitative: true
      horizon: 6
