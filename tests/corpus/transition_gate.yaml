name: transition_gate
doc: >-
  A transition rule over prev./next.: x may not leave landmark l1 while the timer y is still below m2.
  y needs 4 transitions to reach m2, so x reaches l2 after 6 instead of 4 (under both semantics): it waits
  at l0 or stops at l1 (l1/inc could only move on) until y arrives.
quantities:
  x: {landmarks: [l0, l1, l2]}
  y: {landmarks: [m0, m1, m2]}
rules:
- name: gate
  when: prev.x = l1 and prev.y < m2
  transition: true
  constraints:
  - require: next.x = l1
scenarios:
  bratko:
    doc: 'expect: 6'
    initial: {x: l0/std, y: m0/std}
    goal: {x: l2}
    options: {semantics: bratko, quantitative: false, horizon: 6}
  bratko_short:
    doc: 'expect: none'
    initial: {x: l0/std, y: m0/std}
    goal: {x: l2}
    options: {semantics: bratko, quantitative: false, horizon: 5}
  kuipers:
    doc: 'expect: 6'
    initial: {x: l0/std, y: m0/std}
    goal: {x: l2}
    options: {semantics: kuipers, quantitative: false, horizon: 6}
