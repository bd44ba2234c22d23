name: cartpole
doc: >
  The cart-pole of the DeepMind Control Suite (dm_control/suite/cartpole.xml): a cart on a rail, pushed
  by a force, with a pole hinged on it. The pole's angle phi is measured from hanging down, positive
  when the pole leans towards +x: hanging is 0, upright is -pi or +pi. While the force is held the
  cart accelerates at a = F / (cart_mass + pole_mass), and in the cart's frame the pole is a pendulum
  under gravity tilted by beta = atan(a / g): it swings symmetrically about the tilted bottom phi =
  -beta, between the turning points psi = +-A of its angle psi = phi + beta from there. The force may
  change only while the pole is at rest at a turning point, or inside the upright band where a
  feedback controller catches it. So each push (one half swing) moves the next turning point at most
  2 * atan(f_max / ((cart_mass + pole_mass) * g)) further out, and the planner needs
  ceil((pi - upright_band) / (2 * atan(f_max / ((cart_mass + pole_mass) * g)))) swings: 3 at the
  MJCF's numbers. docs/models/cartpole.md derives every rule.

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
      how far from upright a feedback controller takes the pole over: acos(0.995) = 0.09996 rad, the
      suite's own bound for "upright" (_ANGLE_COSINE_RANGE of its sparse reward), rounded
  com: {default: pole_length / 2, doc: hinge to the pole's centre of mass (the capsule is symmetric)}
  f_max: {default: gear * ctrl_max, doc: the largest force the motor applies to the cart}
  weight: {default: (cart_mass + pole_mass) * gravity, doc: "a force of one weight accelerates the cart at g"}
  tilt_max: {default: f_max / weight, unit: "1", doc: "tan of the largest tilt, f_max / weight"}
  # atan(tilt_max) (the expression language has no atan): three half-angle steps t -> t / (1 + sqrt(1 + t**2))
  # bring the angle below pi/16, where the series to t**9 is exact to 1e-8 rad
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
    resolution: 0.01 N
    control: true
  beta:
    doc: the tilt of the pole's effective gravity in the cart's frame, atan(F / weight), positive for F > 0
    landmarks: [b_min: -beta_max, zero: 0, b_max: beta_max]
    unit: rad
    resolution: 0.001 rad
  phi:
    doc: the pole's angle from hanging down, positive towards +x (pi minus the hinge angle, wrapped to [-pi, pi])
    landmarks: [up_l: -pi * rad, band_l: -pi * rad + upright_band, down: 0, band_r: pi * rad - upright_band,
                up_r: pi * rad]
    unit: rad
    resolution: 0.001 rad
  omega:
    doc: the pole's angular rate, d phi / dt (minus the hinge's velocity)
    landmarks: [minf, zero: 0, inf]
    unit: rad/s
    resolution: 0.01 rad/s
  height:
    doc: the centre of mass's height above the hinge, -com * cos(phi)
    landmarks: [bottom: -com, h_band: com * cos(upright_band), top: com]
    unit: m
    resolution: 1 mm
  psi:
    doc: phi + beta, the pole's angle from the tilted bottom (where it would hang while the force is held)
    landmarks: [p_lo: -pi * rad - beta_max, zero: 0, p_hi: pi * rad + beta_max]
    unit: rad
    resolution: 0.001 rad
  amp:
    doc: the amplitude of the swing about the tilted bottom, the largest |psi| of the current push
    landmarks: [zero: 0, a_top: pi * rad]
    unit: rad
    resolution: 0.001 rad
  ahead_r:
    doc: amp - psi, how far the pole can still turn towards +x
    landmarks: [zero: 0, inf]
    unit: rad
    resolution: 0.001 rad
  ahead_l:
    doc: amp + psi, how far the pole can still turn towards -x
    landmarks: [zero: 0, inf]
    unit: rad
    resolution: 0.001 rad
  reach_r:
    doc: amp - beta, the angle phi of the turning point on the +x side
    landmarks: [minf, zero: 0, top: pi * rad, inf]
    unit: rad
    resolution: 0.001 rad
  reach_l:
    doc: amp + beta, minus the angle phi of the turning point on the -x side
    landmarks: [minf, zero: 0, top: pi * rad, inf]
    unit: rad
    resolution: 0.001 rad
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
  # where a feedback controller can hold the pole (rule catch bounds its speed there)
  in_band: phi <= band_l or phi >= band_r

rules:
  - name: pole
    doc: >
      the pole turns with its rate; its height follows the angle (lowest hanging, highest upright); the
      force tilts the pole's effective gravity by beta = atan(F / weight), so its angle from the tilted
      bottom is psi = phi + beta
    constraints:
      - deriv(phi, omega)
      - "function(phi, height)": {points: [[up_l, top], [band_l, h_band], [down, bottom], [band_r, h_band], [up_r, top]]}
      - "function(beta, F)": {points: [[b_min, f_min], [zero, zero], [b_max, f_max]], expr: "weight * tan(beta)"}
      - sum(phi, beta, psi)
  - name: cart
    doc: the force accelerates the cart (and the pole with it) along the rail
    constraints:
      - deriv(v, beta)
      - deriv(x, v)
  - name: amplitude
    doc: >
      the pole stays within the amplitude of its swing about the tilted bottom, and turns back there:
      it is at rest exactly when psi is at -amp or +amp; turning points also give the turning angles
      reach_r and reach_l on either side
    constraints:
      - sum(psi, ahead_r, amp)
      - sum(amp, psi, ahead_l)
      - sum(reach_r, beta, amp)
      - sum(amp, beta, reach_l)
  - name: at_rest
    when: omega = zero
    constraints:
      - require: ahead_r = zero or ahead_l = zero
  - name: swinging
    doc: >
      away from its turning points the pole is inside its swing and the tilted gravity turns it back
      towards the tilted bottom (the sign of its angular acceleration is minus the sign of psi, as amp
      never exceeds pi). At rest the rate's direction is left free so that the force can switch there
      (rule switch_at_rest); the pole still leaves the way the torque says, since the next state is
      checked again
    when: omega != zero
    constraints:
      - require: ahead_r > zero and ahead_l > zero
      - require: >-
          (psi > zero and dir(omega) = dec) or (psi = zero and dir(omega) = std) or (psi < zero and dir(omega) = inc)
  - name: held_force
    doc: >
      while the force is held the tilted gravity is constant and the pendulum keeps its amplitude (the
      energy in the cart's frame is conserved)
    when: dir(F) = std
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
      a held force cannot keep the pole at rest (apart from the tilted pendulum's two equilibria, of no use
      to a plan): a turning point lasts one state unless the force switches there
    transition: true
    when: dir(prev.F) = std and dir(next.F) = std
    constraints:
      - require: prev.omega != zero or next.omega != zero
  - name: catch_r
    doc: >
      inside the upright band the force may follow the pole (feedback), provided the pole would turn back
      before passing upright: then it is slow and a balancing controller can take it
    when: phi >= band_r
    constraints:
      - require: reach_r <= top
  - name: catch_l
    doc: the same on the -x side
    when: phi <= band_l
    constraints:
      - require: reach_l <= top

forbidden:
  # the cart never reaches the rail's end stops
  - {name: end_stop, when: x = left or x = right}

scenarios:
  swingup:
    doc: >
      the suite's swingup task: the pole hanging at rest, the cart centred and still; the goal is the pole
      upright and at rest with the force off, the cart on the rail
    initial: {phi: down/std, omega: zero/std, F: zero/std, x: centre/std, v: zero/std}
    goal: {height: top/std, omega: zero/std, F: zero/std, x: "(left, right)"}
  balance:
    doc: >
      the suite's balance task: the pole at rest just off upright (the suite starts it within 0.034 rad,
      on either side; this is the +x side, the -x side is its mirror image); the same goal
    initial: {phi: band_r..up_r, omega: zero/std, F: zero/std, x: centre/std, v: zero/std}
    goal: {height: top/std, omega: zero/std, F: zero/std, x: "(left, right)"}
default_scenario: swingup
