name: length_zero_at_horizon_six
doc: 'Stall (differential soak): the plan has length 0 but the model spans 6 steps;
  two mult forms over quantities without known values (witnesses in +-10^6). 16 s
  at the lower-bound creep.'
parameters: {}
quantities:
  x:
    landmarks:
    - minf
    - zero
    unit: '1'
    control: true
  y:
    landmarks:
    - zero: 0
    - y1: 2
    - y2: 6
    - inf
    unit: '1'
  z:
    landmarks:
    - minf
    - zero
    unit: '1'
rules:
- name: r0
  when: x in [minf, minf]
  constraints:
  - sum(z, x, y):
    - - zero
      - zero
      - inf
- name: r1
  when: 'true'
  constraints:
  - mult(x, z, y)
  - mult(z, y, x)
- name: r2
  when: (dir(z) = inc) and ((z in [zero, zero]) or (z > minf))
  constraints:
  - sum(y, z, x)
- name: step
  when: 'true'
  transition: true
  constraints:
  - sum(next.y, next.x, next.z)
  - M+(prev.y, prev.x):
    - - inf
      - minf
forbidden:
- name: region
  when: (not (dir(x) in {std, dec})) and (x != zero)
scenarios:
  bratko:
    doc: 'expect: 0'
    initial: {}
    goal:
      y: /inc
      z: minf..zero
    options:
      semantics: bratko
      quantitative: true
      horizon: 6
  kuipers:
    doc: 'expect: 0'
    initial: {}
    goal:
      y: /inc
      z: minf..zero
    options:
      semantics: kuipers
      quantitative: true
      horizon: 6
