name: halving_towards_the_cap
doc: 'Stall of a first fix (halving every witness''s domain, lower half first): x
  has no known value and mult(x, z, y) holds for x = 0 or x >= 3 with z = 1; halving
  drove x towards -10^6, where the product''s bounds crept through a propagation loop
  (760,000 propagations, 51 conflicts, 20 s). Halving |x| first (small magnitudes
  first) answers at once.'
parameters: {}
quantities:
  x:
    landmarks:
    - zero
    - inf
    unit: '1'
  y:
    landmarks:
    - y0: -4
    - zero: 0
    - y2: 4
    - y3: 7
    unit: '1'
  z:
    landmarks:
    - minf
    - zero: 0
    - z1
    - inf
    unit: '1'
rules:
- name: r0
  when: (not (true)) or (not (dir(x) in {std, dec}))
  constraints:
  - sum(x, z, y):
    - - zero
      - zero
      - y0
  - mult(x, y, z):
    - - inf
      - zero
      - z1
- name: r1
  when: (not (z in [minf, minf])) or ((z in (minf, zero)) and (y in [y3, y3]))
  constraints:
  - mult(x, z, y)
forbidden:
- name: region
  when: (dir(z) = dec) and ((true) or (z >= zero))
scenarios:
  bratko:
    doc: 'expect: none'
    initial: {}
    goal:
      x: zero/dec
      y: y0
    path:
      never:
      - (z = minf) or (dir(z) != std)
    options:
      semantics: bratko
      quantitative: true
      horizon: 2
  kuipers:
    doc: 'expect: none'
    initial: {}
    goal:
      x: zero/dec
      y: y0
    path:
      never:
      - (z = minf) or (dir(z) != std)
    options:
      semantics: kuipers
      quantitative: true
      horizon: 2
