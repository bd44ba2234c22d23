name: presolve_drops_function_plan
doc: >-
  Regression: OR-tools 9.15 presolve wrongly proved this CP-SAT model infeasible while the value index
  was linked to its one-hot literals by v == sum(k * b[k]) (the reachability layers fixing some b[k] to
  0); the engine now links them by half-reified equalities over a reachable-values domain, which
  presolve handles. The explicit engine plans x1/dec, zero..z1/inc -> zero..x1/dec, zero..z1/inc (1
  transition, the validator accepts it); CP-SAT at horizon 2 reported no plan of length <= 2. A
  stand-alone OR-tools reproducer of the presolve bug is at the end of this file.
quantities:
  x: {landmarks: [zero, x1, x2]}
  z: {landmarks: [zero, z1, z2, z3]}
rules:
- name: r0
  when: 'true'
  constraints:
  - function(z, x): {points: [[zero, x2], [z1, zero]]}
scenarios:
  s:
    doc: 'expect: 1'
    initial: {x: x1, z: zero..z1}
    goal: {x: zero..x1}
    path: {never: ['x = x2']}
    options: {semantics: bratko, quantitative: false, horizon: 2}

# Stand-alone reproducer (ortools 9.15.6755): prints INFEASIBLE with presolve, OPTIMAL without,
# although x = 9, z = 5 satisfies every constraint.
#
#   from ortools.sat.python import cp_model
#   T = ([(9, z) for z in (5, 9, 12, 13, 17)] + [(10, z) for z in (4, 9, 12, 13, 16, 17, 18, 19, 20)]
#        + [(x, z) for x in (11, 12, 13) for z in range(9, 21)] + [(14, 0)] + [(14, z) for z in range(9, 21)])
#   for presolve in (True, False):
#       m = cp_model.CpModel()
#       x, z = m.new_int_var(0, 14, "x"), m.new_int_var(0, 20, "z")
#       b = [m.new_bool_var(f"b{k}") for k in range(21)]
#       m.add_exactly_one(b)
#       m.add(z == sum(k * b[k] for k in range(21)))
#       for k in range(21):
#           if k not in (4, 5, 8):
#               m.add(b[k] == 0)
#       m.add_allowed_assignments([x, z], T)
#       s = cp_model.CpSolver(); s.parameters.num_workers = 1; s.parameters.cp_model_presolve = presolve
#       print("presolve", presolve, s.status_name(s.solve(m)))
