name: negotiator_step
doc: >
  A tracked robot with front flippers (the iRobot Negotiator) climbing a step, in a side view. P is
  the front axle, where the flippers pivot (pos_x, pos_y); T is the flipper tip (pos_fx, pos_fy); B
  is the far end of the base (pos_bx, pos_by). The step's face stands at x_step and its top is at
  h_step. The same rules hold for every step height and robot size: the landmark values carry the
  numbers, and the planner deduces which approach works. docs/models/negotiator.md explains every
  rule and derives the thresholds that follow from the dimensions.

parameters:
  x0: {default: 0 cm, doc: start of the front axle}
  x_step: {default: 100 cm, doc: the step's face}
  x_goal: {default: 200 cm, doc: where the front axle must end}
  h_step: {default: 20 cm, doc: the step's height}
  f_length: {default: 30 cm, doc: flipper length (axle to tip)}
  b_length: {default: 60 cm, doc: base length (front axle to the far end)}
  drop: {default: 5 cm, doc: the largest drop of the front onto the step that does no harm}
  v_max: {default: 10 cm/s, doc: top track speed}
  reach: {default: b_length + f_length, doc: the robot's largest extent from the axle}

quantities:
  v:
    doc: velocity along the world x axis (towards the step is positive); the track speed is v * cos(hd)
    landmarks: [vmin: -v_max, zero: 0, vmax: v_max]
    unit: cm/s
    control: true
  hd:
    doc: heading; fwd faces the step (the flippers lead), rev faces away from it
    landmarks: [fwd: 0, side: 90, rev: 180]
    unit: deg
    control: true
  theta_f:
    doc: flipper angle relative to the base; 0 points ahead along the base, positive raises the tip
    landmarks: [m180: -180, m90: -90, zero: 0, p90: 90, p180: 180]
    unit: deg
    control: true
  theta_b:
    doc: base pitch; positive lifts the front axle above the far end
    landmarks: [m90: -90, zero: 0, p90: 90]
    unit: deg
  phi:
    doc: absolute flipper angle (theta_f + theta_b), from the heading direction, positive up
    landmarks: [m180: -180, m90: -90, zero: 0, p90: 90, p180: 180]
    unit: deg
  sfx:
    doc: horizontal flipper projection, pos_fx - pos_x
    landmarks: [mF: -f_length, zero: 0, pF: f_length]
    unit: cm
    resolution: 1 cm
  sfy:
    doc: vertical flipper projection, pos_fy - pos_y
    landmarks: [mF: -f_length, zero: 0, pF: f_length]
    unit: cm
    resolution: 1 cm
  sbx:
    doc: horizontal base projection, pos_bx - pos_x
    landmarks: [mL: -b_length, zero: 0, pL: b_length]
    unit: cm
    resolution: 1 cm
  sby:
    doc: vertical base projection, pos_by - pos_y
    landmarks: [mL: -b_length, zero: 0, pL: b_length]
    unit: cm
    resolution: 1 cm
  pos_x:
    doc: front axle, horizontal
    landmarks: [xmin: x0 - reach, x0: x0, xs: x_step, xg: x_goal, xmax: x_goal + reach]
    unit: cm
    resolution: 1 cm
  pos_y:
    doc: front axle, height above the ground
    landmarks: [y0: 0, h: h_step, hdrop: h_step + drop, ymax: h_step + reach]
    unit: cm
    resolution: 1 cm
  pos_fx:
    doc: flipper tip, horizontal
    landmarks: [fxmin: x0 - reach - f_length, fx0: x0, fxs: x_step, fxmax: x_goal + reach + f_length]
    unit: cm
    resolution: 1 cm
  pos_fy:
    doc: flipper tip, height
    landmarks: [fy0: 0, fh: h_step, fymax: h_step + reach + f_length]
    unit: cm
    resolution: 1 cm
  pos_bx:
    doc: far end of the base, horizontal
    landmarks: [bxmin: x0 - reach - b_length, bx0: x0, bxs: x_step, bxmax: x_goal + reach + b_length]
    unit: cm
    resolution: 1 cm
  pos_by:
    doc: far end of the base, height
    landmarks: [by0: 0, bh: h_step, bymax: h_step + reach + b_length]
    unit: cm
    resolution: 1 cm
  c2x:
    doc: pos_x + pos_bx, twice the base's midpoint (where the centre of mass sits), horizontal
    landmarks: [cxmin: 2 * (x0 - reach) - b_length, cxe: 2 * x_step, cxmax: 2 * (x_goal + reach) + b_length]
    unit: cm
    resolution: 1 cm
  c2y:
    doc: pos_y + pos_by, twice the base midpoint's height
    landmarks: [cy0: 0, cyh: 2 * h_step, cymax: 2 * (h_step + reach) + b_length]
    unit: cm
    resolution: 1 cm

conditions:
  # where the front axle P and the far end B are
  p_free: pos_y > y0 and not (pos_y = h and pos_x >= xs)
  b_free: pos_by > by0 and not (pos_by = bh and pos_bx >= bxs)
  t_rests: pos_fy = fy0 or (pos_fy = fh and pos_fx >= fxs)
  # the base spans the edge, its lower end below the top (it rests on the corner and slopes up in +x)
  over_edge_front: pos_bx <= bxs and pos_x >= xs and pos_y >= h and pos_by < bh
  over_edge_rear: pos_x <= xs and pos_bx >= bxs and pos_by >= bh and pos_y < h
  # how the front axle can be held up (closed sets: a transition stays inside one of them)
  p_on_flippers: t_rests and sfy <= zero
  p_flipper_on_edge: pos_x <= xs and pos_y <= h and pos_fx >= fxs and pos_fy >= fh and pos_by = by0
  p_base_on_corner: pos_bx <= bxs and pos_x >= xs and pos_y >= h and pos_by = by0 and c2x <= cxe
  p_cantilever: pos_by = bh and pos_bx >= bxs and c2x >= cxe
  p_small_drop: pos_x >= xs and pos_y in [h, hdrop] and dir(pos_y) != inc and c2x >= cxe
  p_tips_back: pos_x <= xs and pos_bx >= bxs and pos_by >= bh and c2x >= cxe
  p_held: >-
    p_on_flippers or p_flipper_on_edge or p_base_on_corner or p_cantilever or p_small_drop or p_tips_back
  # how the far end can be held up
  b_on_corner_front: pos_bx <= bxs and pos_x >= xs and pos_y >= h and c2x >= cxe
  b_on_corner_rear: pos_x <= xs and pos_bx >= bxs and pos_by >= bh
  # the robot stands on its flipper tips, which reach back under the base (a see-saw)
  b_on_flippers: >-
    pos_fy = fy0 and pos_y > y0 and pos_x <= xs and ((sfx < zero and sbx < zero) or (sfx > zero and sbx > zero))
  b_held: b_on_corner_front or b_on_corner_rear or b_on_flippers
  turning: hd > fwd and hd < rev

rules:
  - name: geometry
    doc: the flipper tip, the base's far end and the base midpoint from the axle and the projections
    constraints:
      - sum(theta_f, theta_b, phi)
      - "function(phi, sfy)": {points: [[m180, zero], [m90, mF], [zero, zero], [p90, pF], [p180, zero]],
                               expr: "f_length * sin(phi)"}
      - "function(theta_b, sby)": {points: [[m90, pL], [zero, zero], [p90, mL]], expr: "-b_length * sin(theta_b)"}
      - sum(pos_x, sfx, pos_fx): [[x0, zero, fx0], [xs, zero, fxs]]
      - sum(pos_y, sfy, pos_fy): [[h, zero, fh]]
      - sum(pos_x, sbx, pos_bx): [[x0, zero, bx0], [xs, zero, bxs]]
      - sum(pos_y, sby, pos_by): [[h, zero, bh]]
      - sum(pos_x, pos_bx, c2x): [[xs, bxs, cxe]]
      - sum(pos_y, pos_by, c2y): [[h, bh, cyh]]
  - name: driving
    doc: the tracks move the axle along x, on the ground, on the step, or over the edge
    constraints:
      - deriv(pos_x, v)
  - name: facing_step
    when: hd = fwd
    constraints:
      - "function(phi, sfx)": {points: [[m180, mF], [m90, zero], [zero, pF], [p90, zero], [p180, mF]],
                               expr: "f_length * cos(phi)"}
      - "function(theta_b, sbx)": {points: [[m90, zero], [zero, mL], [p90, zero]], expr: "-b_length * cos(theta_b)"}
  - name: facing_away
    when: hd = rev
    constraints:
      - "function(phi, sfx)": {points: [[m180, pF], [m90, zero], [zero, mF], [p90, zero], [p180, pF]],
                               expr: "-f_length * cos(phi)"}
      - "function(theta_b, sbx)": {points: [[m90, zero], [zero, pL], [p90, zero]], expr: "b_length * cos(theta_b)"}
  - name: turn_in_place
    doc: the heading changes only while the robot stands on flat ground with the tracks and flippers still
    when: turning or dir(hd) != std
    constraints:
      - require: "v = zero and dir(v) = std and dir(theta_f) = std and pos_y = y0 and pos_by = by0 and pos_x < xs"
      - "function(hd, sbx)": {points: [[fwd, mL], [side, zero], [rev, pL]], expr: "-b_length * cos(hd)"}
  - name: turn_flipper_ahead
    when: turning and phi in (m90, p90)
    constraints:
      - M-(hd, sfx): [[side, zero]]
  - name: turn_flipper_behind
    when: turning and (phi < m90 or phi > p90)
    constraints:
      - M+(hd, sfx): [[side, zero]]
  - name: turn_flipper_upright
    when: turning and (phi = m90 or phi = p90)
    constraints:
      - constant(sfx, zero)
  - name: flippers_carry_front
    doc: with the tip pressed on a surface and the far end down, rotating the flipper tilts the base the other way (M-)
    when: t_rests and phi in (m90, zero) and (pos_by = by0 or pos_by = bh) and p_free
    constraints:
      - M-(theta_f, theta_b)
  - name: flippers_free
    doc: with both ends of the base resting on one level the base lies flat whatever the flipper does
    when: (pos_y = y0 and pos_by = by0) or (pos_y = h and pos_by = bh and pos_x >= xs and pos_bx >= bxs)
    constraints:
      - constant(theta_b, zero)
  - name: flippers_held
    doc: a held flipper turns with the base (M+)
    when: dir(theta_f) = std
    constraints:
      - M+(theta_b, phi)
  - name: base_on_corner
    doc: a base spanning the edge rests on the corner, so its midpoint is beyond the edge exactly when it is above the top
    when: over_edge_front or over_edge_rear
    constraints:
      - require: "(c2x < cxe and c2y < cyh) or (c2x = cxe and c2y = cyh) or (c2x > cxe and c2y > cyh)"
  - name: front_supported
    doc: the front axle is off the ground and off the top only while something holds it up
    when: p_free
    constraints:
      - require: p_held
  - name: rear_supported
    when: b_free
    constraints:
      - require: b_held
  - name: front_support_continues
    doc: >
      across a transition where the axle is in the air, one way of holding it holds at both ends, so it
      cannot jump from one support to another (or fall) in between
    transition: true
    when: prev.p_free or next.p_free
    constraints:
      - require: >-
          (prev.p_on_flippers and next.p_on_flippers) or (prev.p_flipper_on_edge and next.p_flipper_on_edge)
          or (prev.p_base_on_corner and next.p_base_on_corner) or (prev.p_cantilever and next.p_cantilever)
          or (prev.p_small_drop and next.p_small_drop) or (prev.p_tips_back and next.p_tips_back)
  - name: rear_support_continues
    transition: true
    when: prev.b_free or next.b_free
    constraints:
      - require: >-
          (prev.b_on_corner_front and next.b_on_corner_front) or (prev.b_on_corner_rear and next.b_on_corner_rear)
          or (prev.b_on_flippers and next.b_on_flippers)

forbidden:
  - {name: axle_in_step, when: "pos_x > xs and pos_y < h"}
  - {name: tip_in_step, when: "pos_fx > fxs and pos_fy < fh"}
  - {name: base_end_in_step, when: "pos_bx > bxs and pos_by < bh"}
  - name: base_through_corner
    when: "(pos_y = h and pos_x > xs and pos_bx < bxs and pos_by < bh) or (pos_by = bh and pos_bx > bxs and pos_x < xs and pos_y < h)"
  - name: flipper_jammed_on_face
    when: "pos_fx = fxs and pos_fy > fy0 and pos_fy < fh and sfy < zero"
  - name: flipper_through_corner
    when: "(pos_fy = fh and pos_fx > fxs and pos_x < xs and pos_y < h) or (pos_x > xs and pos_fx <= fxs and pos_fy < fh)"

costs:
  - name: weight_on_flipper_tips
    doc: >
      carrying the robot's weight on the flipper tips, the axle lifted off the ground, is very unstable
      (the paper's reason to prefer Approach 1 where both work): each such state costs one more
    when: pos_fy = fy0 and p_free

scenarios:
  forward:
    doc: facing the step, stationary on the ground, flippers ahead on the ground; end on the step at x_goal, stopped
    initial: &start
      {pos_x: x0/std, pos_y: y0/std, pos_by: by0/std, theta_b: zero/std, theta_f: zero/std, hd: fwd/std, v: zero/std}
    goal: &goal {pos_x: xg, v: zero/std, theta_b: zero/std, theta_f: "*/std", hd: "*/std"}
    options: {quantitative: true}
  reverse:
    doc: the same start facing away from the step
    initial: {pos_x: x0/std, pos_y: y0/std, pos_by: by0/std, theta_b: zero/std, theta_f: zero/std, hd: rev/std, v: zero/std}
    goal: *goal
    options: {quantitative: true}
  forward_qualitative:
    doc: the forward start without the numeric layer
    initial: *start
    goal: *goal
    options: {quantitative: false}
  reverse_qualitative:
    initial: {pos_x: x0/std, pos_y: y0/std, pos_by: by0/std, theta_b: zero/std, theta_f: zero/std, hd: rev/std, v: zero/std}
    goal: *goal
    options: {quantitative: false}
  forward_approach1:
    doc: the forward start, never turning (so never backing onto the step) - an Approach 1 plan or none
    initial: *start
    goal: *goal
    path: {always: ["hd = fwd"]}
    options: {quantitative: true}
  forward_approach2:
    doc: the forward start, the base end over the top before the axle reaches the edge - an Approach 2 plan or none
    initial: *start
    goal: *goal
    path: {sometime: ["pos_bx > bxs and pos_x < xs"]}
    options: {quantitative: true}
default_scenario: forward
