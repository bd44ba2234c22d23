name: cartpole
doc: >
  The cart-pole of the DeepMind Control Suite (dm_control/suite/cartpole.xml): a cart on a rail, pushed
  along it by a force, with a pole hinged on it. The pole's angle phi is measured from hanging down,
  positive when the pole leans towards +x: hanging is 0, upright is -pi or +pi. While the force is held
  the cart accelerates at F / (cart_mass + pole_mass), and in the cart's frame the pole is a pendulum
  under gravity tilted by beta = atan(F / weight): it swings symmetrically about the tilted bottom
  phi = -beta, keeping the amplitude amp of its angle psi = phi + beta from there. Outside the upright
  band the force changes only while the pole is at rest at a turning point, so one push (a half swing)
  moves the next turning point at most 2 * beta_max further out, and the swing-up needs
  ceil((pi - upright_band) / (2 * beta_max)) pushes: 3 at the MJCF's numbers, where a direct lift would
  need more than 21 times the force. The model has no clock, so the rail bounds the cart only through its
  end stops, not the length of a push. docs/models/cartpole.md derives every rule and compares with MuJoCo.

parameters:
  pole_length: {default: 1 m, doc: "pole_1's capsule runs from 0 0 0 to 0 0 1 on the hinge"}
  pole_mass: {default: 0.1 kg, doc: "pole_1's geom mass"}
  cart_mass: {default: 1 kg, doc: "the cart's geom mass"}
  gear: {default: 10 N, doc: "the slide motor's gear: newtons per unit of command"}
  ctrl_max: {default: 1, unit: "1", doc: "the motor's ctrlrange is [-ctrl_max, ctrl_max]"}
  rail: {default: 1.8 m, doc: "the slider joint's range is [-rail, rail]"}
  gravity: {default: 9.81 m/s**2, doc: "MuJoCo's default gravity (the MJCF does not change it)"}
  upright_band:
    default: 0.1 rad
    doc: >
      how close to upright a balancing controller takes the pole over: acos(0.995) = 0.09996 rad, the
      suite's own bound for "upright" (_ANGLE_COSINE_RANGE of its sparse reward), rounded
  com: {default: pole_length / 2, doc: hinge to the pole's centre of mass (the capsule is symmetric)}
  f_max: {default: gear * ctrl_max, doc: the largest force the motor applies to the cart}
  weight: {default: (cart_mass + pole_mass) * gravity, unit: N, doc: "the force that accelerates cart and pole at g"}
  tilt_max: {default: f_max / weight, unit: "1", doc: "tan of the largest tilt"}
  # beta_max = atan(tilt_max), written without atan (the expression language has none): three half-angle
  # steps t -> t / (1 + sqrt(1 + t**2)) bring the angle below pi/16, where the series to t**9 is exact to 1e-8
  t1: {default: tilt_max / (1 + sqrt(1 + tilt_max**2)), unit: "1"}
  t2: {default: t1 / (1 + sqrt(1 + t1**2)), unit: "1"}
  t3: {default: t2 / (1 + sqrt(1 + t2**2)), unit: "1"}
  beta_max:
    default: 8 * (t3 - t3**3 / 3 + t3**5 / 5 - t3**7 / 7 + t3**9 / 9) * rad
    doc: the largest tilt of the pole's effective gravity, atan(f_max / weight)

quantities:
  F:
    doc: the force on the cart along +x, the actuator's command times the gear (ctrl = F / gear)
    landmarks: [f_min: -f_max, zero: 0, f_max: f_max]
    unit: N
    resolution: 0.001 N
    control: true
  beta:
    doc: the tilt of the pole's effective gravity in the cart's frame, atan(F / weight)
    landmarks: [b_min: -beta_max, zero: 0, b_max: beta_max]
    unit: rad
    resolution: 0.0001 rad
  phi:
    doc: the pole's angle from hanging down, positive towards +x (pi minus the hinge angle, wrapped to [-pi, pi])
    landmarks: [up_l: -pi * rad, band_l: -pi * rad + upright_band, band_r: pi * rad - upright_band, up_r: pi * rad]
    unit: rad
    resolution: 0.0001 rad
  omega:
    doc: the pole's angular rate, d phi / dt (minus the hinge's angular velocity)
    landmarks: [minf, zero: 0, inf]
    unit: rad/s
    resolution: 0.01 rad/s
  psi:
    doc: phi + beta, the pole's angle from the tilted bottom (where it would hang while the force is held)
    landmarks: [p_min: -pi * rad - beta_max, zero: 0, p_max: pi * rad + beta_max]
    unit: rad
    resolution: 0.0001 rad
  swing:
    doc: "|psi|, how far the pole is from the tilted bottom"
    landmarks: [zero: 0, s_max: pi * rad + beta_max]
    unit: rad
    resolution: 0.0001 rad
  amp:
    doc: the amplitude of the swing about the tilted bottom, which a held force keeps
    landmarks: [zero: 0, a_top: pi * rad]
    unit: rad
    resolution: 0.0001 rad
  gap:
    doc: amp - swing, how far the pole still turns before its next turning point
    landmarks: [zero: 0, g_max: pi * rad]
    unit: rad
    resolution: 0.0001 rad
  tilt:
    doc: "|beta|"
    landmarks: [zero: 0, t_max: beta_max]
    unit: rad
    resolution: 0.0001 rad
  reach:
    doc: amp + tilt, |phi| of the farther turning point (they lie at -beta - amp and -beta + amp)
    landmarks: [zero: 0, top: pi * rad]
    unit: rad
    resolution: 0.0001 rad
  x:
    doc: the cart's position on the rail (the slider joint)
    landmarks: [left: -rail, centre: 0, right: rail]
    unit: m
    resolution: 1 mm
  v:
    doc: the cart's velocity (the slider joint's)
    landmarks: [minf, zero: 0, inf]
    unit: m/s
    resolution: 0.01 m/s

conditions:
  # strictly inside the upright band, where a balancing controller holds the pole (rule feedback)
  in_band: phi < band_l or phi > band_r

rules:
  - name: pole
    doc: >
      the pole turns with its rate; the force tilts the pole's effective gravity by beta = atan(F / weight),
      psi = phi + beta is the angle from the tilted bottom, and swing and tilt are the magnitudes of psi and
      beta the pendulum rules add up
    constraints:
      - deriv(phi, omega)
      - "function(beta, F)": {points: [[b_min, f_min], [zero, zero], [b_max, f_max]], expr: "weight * tan(beta)"}
      - sum(phi, beta, psi)
      - "function(psi, swing)": {points: [[p_min, s_max], [zero, zero], [p_max, s_max]], expr: "abs(psi)"}
      - "function(beta, tilt)": {points: [[b_min, t_max], [zero, zero], [b_max, t_max]], expr: "abs(beta)"}
  - name: cart
    doc: >
      the force accelerates the cart (with the pole) along the rail; without a clock nothing ties how far
      the cart goes to how long a push lasts, so the rail enters only through the end stops
    constraints:
      - deriv(v, beta)
      - deriv(x, v)
  - name: pendulum
    doc: >
      outside the upright band the pole is a pendulum in the tilted gravity: it stays within its
      amplitude (gap >= 0), and both its turning points lie within a half turn of hanging (reach <= pi):
      it never passes over the top, and it enters the band slowly, to turn back before upright, where a
      balancing controller can take it
    when: not in_band
    constraints:
      - sum(swing, gap, amp)
      - sum(amp, tilt, reach)
  - name: turning_point
    doc: the pendulum is at rest exactly at a turning point, where swing = amp
    when: omega = zero and not in_band
    constraints:
      - constant(gap, zero)
  - name: swinging
    doc: >
      away from its turning points the tilted gravity turns the pole back towards the tilted bottom: the
      sign of its angular acceleration is minus the sign of psi (|psi| < pi)
    when: omega != zero and not in_band
    constraints:
      - require: >-
          (psi > zero and dir(omega) = dec) or (psi = zero and dir(omega) = std) or (psi < zero and dir(omega) = inc)
  - name: held_force
    doc: >
      while the force is held the tilted gravity is constant and the pendulum keeps its amplitude (its
      energy in the cart's frame is conserved)
    when: dir(F) = std and not in_band
    constraints:
      - constant(amp)
  - name: switch_at_rest
    doc: >
      outside the upright band the force changes only while the pole is at rest at a turning point, in no
      time: each push lasts a whole half swing, and the new amplitude is |phi + beta| of the new tilt
    transition: true
    when: (dir(prev.F) != std or dir(next.F) != std) and not (prev.in_band and next.in_band)
    constraints:
      - require: prev.omega = zero and next.omega = zero
  - name: no_rest
    doc: >
      a held force cannot keep the pendulum at rest (but at its two equilibria, of no use to a plan): a
      turning point lasts one state unless the force switches there
    transition: true
    when: dir(prev.F) = std and dir(next.F) = std and not prev.in_band
    constraints:
      - require: prev.omega != zero or next.omega != zero
  - name: feedback
    doc: >
      inside the band the balancing controller moves the force with the pole (rule switch_at_rest does not
      apply) and holds it up: the pendulum rules are off, and amp, gap and reach, which no longer describe
      the motion, are kept as they were on entry. Near upright the pole's angular acceleration is
      (a - g sin(pi - phi)) / 0.6885 m (a = F / (cart_mass + pole_mass)): a push dominates gravity's pull
      (at most g * upright_band = 0.98 m/s**2 in the band), so the rate turns the way the force pushes
    when: in_band
    constraints:
      - deriv(omega, beta)
      - constant(amp)
      - constant(gap)
      - constant(reach)

forbidden:
  # the cart never reaches the rail's end stops
  - {name: end_stop, when: x = left or x = right}

scenarios:
  swingup:
    doc: >
      the suite's swingup task: the pole hanging at rest (amp = zero at rest with the force off puts phi at
      0), the cart centred and still; the goal is the pole upright and at rest with the force off, the cart
      on the rail. It names the upright on the +x side: a swing-up to the -x side is its mirror image
    initial: {phi: band_l..band_r/std, amp: zero, omega: zero/std, F: zero/std, x: centre/std, v: zero/std}
    goal: {phi: up_r/std, omega: zero/std, F: zero/std, x: "(left, right)"}
  balance:
    doc: >
      the suite's balance task: the pole at rest just off upright (the suite starts it within 0.034 rad of
      it, on either side; this is the +x side, the -x side is its mirror image); the same goal
    initial: {phi: band_r..up_r, omega: zero/std, F: zero/std, x: centre/std, v: zero/std}
    goal: {phi: up_r/std, omega: zero/std, F: zero/std, x: "(left, right)"}
default_scenario: swingup

# the suite's own physics, initial states and reward; the quantities as the table in docs/models/cartpole.md
# maps them (I / (m l) = 0.034425 / 0.05 = 0.6885 m: the pole's inertia about the hinge over its moment arm)
plant:
  suite: {domain: cartpole, task: swingup, scenarios: {balance: balance}}
  episode: 1000
  success_return: 800
  quantities:
    phi: {joint: hinge_1, unit: rad, sign: -1, offset: 3.141592653589793, period: 6.283185307179586}
    omega: {joint: hinge_1, derivative: 1, unit: rad/s, sign: -1}
    x: {joint: slider, unit: m}
    v: {joint: slider, derivative: 1, unit: m/s}
    beta: {expression: atan(F / weight), unit: rad}
    tilt: {expression: abs(beta), unit: rad}
    psi: {expression: phi + beta, unit: rad}
    swing: {expression: abs(psi), unit: rad}
    amp:
      expression: acos(max(-1, min(1, cos(psi) - 0.6885 * m * omega**2 * cos(beta) / (2 * gravity))))
      unit: rad
    gap: {expression: amp - swing, unit: rad}
    reach: {expression: amp + tilt, unit: rad}
  controls:
    F: {actuator: slide, unit: N, limit: f_max}
