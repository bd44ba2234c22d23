name: mult_caps_witnesses
doc: >-
  Regression (found by tests/test_differential.py): CP-SAT's mult witness form read a variable's upper
  bound as wx.proto.domain[-1], which the ortools 9.15 Python proto wrapper answers with 0, and its
  product and abs definitions carry no enforcement literal, so any declared mult capped |w_x| and |w_y|
  at |lower bound| (here 0) in every state, even where its rule never holds. The explicit engine and
  the validator accept both plans below (x = 5 inside zero..top); CP-SAT reported "no numeric witness
  values fit the initial state" (inside) and "no plan of length <= 2" (rise).
quantities:
  x: {landmarks: [zero: 0, top: 10]}
  y: {landmarks: [zero: 0, top: 10]}
  z: {landmarks: [zero: 0, top: 10]}
rules:
- name: never_active
  when: 'false'
  constraints:
  - mult(x, y, z)
scenarios:
  inside:
    doc: 'expect: 0'
    initial: {x: zero..top/std, y: zero/std, z: zero/std}
    goal: {x: zero..top}
    options: {semantics: bratko, quantitative: true, horizon: 2}
  rise:
    doc: 'expect: 2'
    initial: {x: zero/std, y: zero/std, z: zero/std}
    goal: {x: top}
    options: {semantics: bratko, quantitative: true, horizon: 2}
