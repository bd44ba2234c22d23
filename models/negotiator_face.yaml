extends: negotiator_statics.yaml
name: negotiator_face
doc: >
  The statics-aware Negotiator model with the face climb of Approach 2. The far end slides up the step's face
  only with the flippers folded back under the base, inside a window of flipper angles computed from the robot
  (cpqplan.domains.face_climb.fold_window), and at the tracks' speed. With the base resting on the corner, the
  flipper tips hold the front up only behind the centre of mass, and the tracks drive towards the face only
  while the pitch steepens and the flippers stand under the front. The rest is the statics-aware model's.
  docs/models/negotiator-statics.md, "The face-climb model", explains the rules.

parameters:
  fold_from: {default: 179 deg, doc: "the face climb's window of flipper angles, from -fold_from (folded furthest back)"}
  fold_to: {default: 160 deg, doc: "... to -fold_to: less folded, the robot stands up off the face or the contacts jam"}

quantities:
  theta_f:
    doc: >
      flipper angle relative to the base. The face climb's window is a pair of landmarks: only folded back
      under the base, between mfa and mfb, does the far end slide up the face
    landmarks: [m180: -180, mfa: -fold_from, mfb: -fold_to, m90: -90, zero: 0, p90: 90, p180: 180]
    resolution: 0.5 deg
    unit: deg
    control: true
  phi:
    doc: >
      absolute flipper angle (theta_f + theta_b). Two more landmarks between -180 and -90 deg keep the numeric
      envelopes of the flipper's projections within a centimetre there (one 90 deg interval leaves 6 cm of
      slack on where the tips are, enough to put them behind the COM when they are not)
    landmarks: [m180: -180, m150: -150, m120: -120, m90: -90, zero: 0, p90: 90, p180: 180]
    unit: deg
  ftc:
    doc: comx - pos_fx, how far the COM lies beyond the flipper tips towards the step's face
    landmarks: [ftmin: -(reach + b_length), zero: 0, ftmax: reach + b_length]
    unit: cm
    resolution: 1 mm

conditions:
  # with the base resting on the corner the tips hold the front up only if the COM lies between them and the
  # corner; tips reaching towards the face beyond the COM would tip it back onto its front
  p_on_flippers: t_rests and sfy <= zero and (not over_edge_rear or ftc >= zero)
  # the see-saw (the tips under the base) lifts the far end only against the face or beyond it
  b_on_flippers: >-
    pos_fy = fy0 and pos_y > y0 and pos_x <= xs and ((sfx < zero and sbx < zero) or (sfx > zero and sbx > zero))
    and (pos_bx >= bxs or pos_by = by0)
  # the far end climbs the face, the tracks reversing
  b_face_climb: hd = rev and pos_bx = bxs and pos_by > by0 and pos_by < bh

rules:
  - name: tips_and_com
    doc: where the COM is against the flipper tips
    constraints:
      - sum(pos_fx, ftc, comx): [[fxs, zero, cxs]]
  - name: face_climb_window
    doc: >
      the far end climbs the face only with the flippers inside the window: outside it the contacts jam or the
      end stalls. The window holds at both ends of every transition into, within or out of the face climb, so
      the flippers cannot leave it on the way to the top (a region forbidden in states only would let them)
    transition: true
    when: prev.b_face_climb or next.b_face_climb
    constraints:
      - require: "prev.theta_f in [mfa, mfb] and next.theta_f in [mfa, mfb]"
  - name: driving
    doc: the tracks move the axle along x, except while the far end climbs the face
    when: not b_face_climb
    constraints:
      - deriv(pos_x, v)
  - name: face_climb
    doc: the far end's roller slides up the face at the tracks' speed
    when: b_face_climb
    constraints:
      - deriv(pos_by, v)

forbidden:
  - name: wheelie
    doc: >
      the base resting on the corner, the front below the top: driving towards the face steepens the pitch
      (the base pivots on the corner), and with the flippers reaching back towards the face the front stays
      down, so the robot stands up on the face; the flippers must first stand under the front
    when: "over_edge_rear and v > zero and (dir(theta_b) != dec or phi < m90)"
