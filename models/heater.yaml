name: heater
doc: >
  A room warmed by an electric heater whose power is the control. The room's temperature rises or
  falls with the net heat flow, the heater's power minus the heat lost through the walls, and the
  loss grows with the difference between the room and the outside temperature (it is zero when they
  are equal). With the heater off the room stays at the outside temperature. To hold the room steady
  at the comfort temperature the heater must deliver exactly the loss at that temperature (for walls
  of conductance k that is k * (comfort - outside)), so a plan has to turn the heater up to that
  holding power. With the power held at the holding value the room warms and settles exactly at the
  comfort temperature, the single behaviour QSIM predicts.
parameters:
  t_outside: {default: 5 degC, doc: outside temperature}
  t_comfort: {default: 20 degC, doc: the temperature the room should be held at}
  conductance: {default: 100 W/K, doc: heat lost through the walls per kelvin of difference}
  max_power: {default: 2500 W, doc: the heater's rated power}
quantities:
  power:
    doc: heat delivered by the heater (the control)
    landmarks: [zero: 0, hold: conductance * (t_comfort - t_outside), max: max_power]
    unit: W
    resolution: 1 W
    control: true
  temp:
    doc: room temperature
    landmarks: [outside: t_outside, comfort: t_comfort, inf]
    unit: degC
    resolution: 0.1
  gap:
    doc: room temperature minus outside temperature
    landmarks: [zero: 0, comfort: t_comfort - t_outside, inf]
    unit: K
    resolution: 0.1 K
  loss:
    doc: heat flow out through the walls
    landmarks: [zero: 0, at_comfort: conductance * (t_comfort - t_outside), inf]
    unit: W
    resolution: 1 W
  net:
    doc: net heat flow into the room (power minus loss)
    landmarks: [minf, zero: 0, inf]
    unit: W
    resolution: 1 W
rules:
  - name: room
    doc: the loss rises with the temperature difference; the room warms with the net heat flow
    constraints:
      - M+(temp, gap): [[outside, zero], [comfort, comfort]]
      - M+(gap, loss): [[zero, zero], [comfort, at_comfort]]
      - sum(net, loss, power): [[zero, at_comfort, hold]]
      - deriv(temp, net)
scenarios:
  warm_up:
    doc: the heater is off and the room at the outside temperature; hold the room steady at comfort
    initial: {power: zero/std, temp: outside/std}
    goal: {temp: comfort/std}
    options: {quantitative: false}
  warm_up_numeric:
    doc: the same with the numeric layer on
    initial: {power: zero/std, temp: outside/std}
    goal: {temp: comfort/std}
    options: {quantitative: true}
  switched_on:
    doc: >
      the heater has just been set to the holding power in a cold room; simulated with the control
      held, the room warms and settles at comfort
    initial: {power: hold/std, temp: outside}
    goal: {temp: comfort/std}
    options: {quantitative: false}
default_scenario: warm_up
