name: forbidden_airlock
doc: >-
  A forbidden region over two quantities: the inner door x may not open (x above shut) while the pressure
  difference p is above zero. The pump (a control) lowers p: rate = -pump, deriv(p, rate), and p can only
  come to rest at zero once the pump is off again. Without the region the door opens in 4 transitions;
  with it p must reach zero first: 7 transitions under bratko, 8 under kuipers (also with witnesses).
quantities:
  x: {landmarks: [shut, half, open]}
  p: {landmarks: [zero: 0, high: 10]}
  pump: {landmarks: [zero: 0, full: 5], control: true}
  rate: {landmarks: [minf, zero: 0, inf]}
rules:
- name: pumping
  when: 'true'
  constraints:
  - minus(pump, rate)
  - deriv(p, rate)
forbidden:
- name: door_under_pressure
  when: x > shut and p > zero
scenarios:
  bratko:
    doc: 'expect: 7'
    initial: {x: shut/std, p: high/std, pump: zero/std}
    goal: {x: open}
    options: {semantics: bratko, quantitative: false, horizon: 8}
  kuipers:
    doc: 'expect: 8'
    initial: {x: shut/std, p: high/std, pump: zero/std}
    goal: {x: open}
    options: {semantics: kuipers, quantitative: false, horizon: 8}
  numeric:
    doc: 'expect: 7'
    initial: {x: shut/std, p: high/std, pump: zero/std}
    goal: {x: open}
    options: {semantics: bratko, quantitative: true, horizon: 8}
