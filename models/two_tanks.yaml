name: two_tanks
doc: >
  Two tanks in cascade. A constant inflow fills tank A; A drains into tank B through an outlet whose
  flow rises with the amount in A; B drains out the same way. Each drain is monotonic in the amount,
  and its flow equals the inflow exactly at the tank's equilibrium amount (for a linear drain with
  time constant tau, that amount is inflow * tau). Filling both tanks from empty, A rises
  monotonically to its equilibrium. B lags behind: B cannot reach its equilibrium before A does, and
  until A is steady the qualitative model cannot tell whether B's net inflow is growing or shrinking,
  so QSIM branches on it (the classic "chatter" of the cascade); every behaviour ends with both tanks
  steady at their equilibria.
parameters:
  inflow_rate: {default: 0.5 l/s, doc: constant flow into tank A}
  tau_a: {default: 40 s, doc: time constant of A's drain (equilibrium amount over outflow)}
  tau_b: {default: 60 s, doc: time constant of B's drain}
quantities:
  inflow:
    landmarks: [zero: 0, if: inflow_rate, inf]
    unit: l/s
    resolution: 0.01 l/s
  amount_a:
    landmarks: [zero: 0, eq: inflow_rate * tau_a, inf]
    unit: l
    resolution: 0.1 l
  flow_ab:
    doc: the flow out of A into B
    landmarks: [zero: 0, if: inflow_rate, inf]
    unit: l/s
    resolution: 0.01 l/s
  net_a:
    landmarks: [minf, zero: 0, inf]
    unit: l/s
    resolution: 0.01 l/s
  amount_b:
    landmarks: [zero: 0, eq: inflow_rate * tau_b, inf]
    unit: l
    resolution: 0.1 l
  outflow:
    doc: the flow out of B
    landmarks: [zero: 0, if: inflow_rate, inf]
    unit: l/s
    resolution: 0.01 l/s
  net_b:
    landmarks: [minf, zero: 0, inf]
    unit: l/s
    resolution: 0.01 l/s
rules:
  - name: tank_a
    doc: A's drain flow rises with its amount, reaching the inflow at A's equilibrium; A changes with its net flow
    constraints:
      - constant(inflow)
      - M+(amount_a, flow_ab): [[zero, zero], [eq, if]]
      - sum(net_a, flow_ab, inflow): [[zero, if, if]]
      - deriv(amount_a, net_a)
  - name: tank_b
    doc: the same for B, fed by A's drain
    constraints:
      - M+(amount_b, outflow): [[zero, zero], [eq, if]]
      - sum(net_b, outflow, flow_ab): [[zero, if, if]]
      - deriv(amount_b, net_b)
scenarios:
  fill:
    doc: fill both tanks from empty until B is steady at its equilibrium
    initial: {amount_a: zero, amount_b: zero, inflow: if/std}
    goal: {amount_b: eq/std}
    options: {quantitative: false}
  fill_numeric:
    doc: the same with the numeric layer on
    initial: {amount_a: zero, amount_b: zero, inflow: if/std}
    goal: {amount_b: eq/std}
    options: {quantitative: true}
  fill_a:
    doc: the same start; the goal is tank A steady at its equilibrium (B still filling, or also steady)
    initial: {amount_a: zero, amount_b: zero, inflow: if/std}
    goal: {amount_a: eq/std}
    options: {quantitative: false}
default_scenario: fill
