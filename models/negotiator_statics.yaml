extends: negotiator_step.yaml
name: negotiator_statics
doc: >
  The Negotiator step model with statics: the robot tips over the step's corner when its centre of mass
  (COM) passes the corner, not when the base's midpoint does. The COM sits com_lead ahead of the base's
  midpoint along the base and com_height above the line the base rests on; every rule that asks whether
  the midpoint is beyond the corner while the base rests on it asks it of the COM here. The rest is the
  kinematic model's. docs/models/negotiator-statics.md derives the quantities and the thresholds.

parameters:
  com_lead: {default: 3.36 cm, doc: "the COM's lead ahead of the base's midpoint, along the base (flippers at -90 deg)"}
  com_height: {default: 2.26 cm, doc: the COM's height above the track's bottom line (flippers at -90 deg)}
  tip_pitch: {default: 75 deg, doc: the steepest base pitch a climb may use}

quantities:
  theta_b:
    doc: >
      base pitch; positive lifts the front axle above the far end. The tip-over pitch is a landmark:
      beyond it the robot falls over backwards (forbidden below), and the envelopes of the functions of
      the pitch are drawn over (0, tip) and (tip, 90 deg) instead of one wide interval
    landmarks: [m90: -90, mtip: -tip_pitch, zero: 0, ptip: tip_pitch, p90: 90]
    unit: deg
    resolution: 0.1 deg
  ka:
    doc: >
      the COM's rise over the base end along the base, a * sin(theta_b) = -(a / b_length) * sby, where
      a = b_length / 2 + com_lead is the COM's lever from the base end
    landmarks: [kamin: -(b_length / 2 + com_lead), zero: 0, kamax: b_length / 2 + com_lead]
    unit: cm
    resolution: 1 mm
  ke:
    doc: >
      the height's cost, com_height * sin(theta_b)^2 / cos(theta_b), negated: a COM above the sloping
      base must pass the corner by that much more (past the tip-over pitch, a forbidden region, the cap
      keeps it finite)
    landmarks: [kemin: -com_height / cos(tip_pitch), zero: 0]
    unit: cm
    resolution: 1 mm
  kk:
    doc: ka + ke, the COM's effective height over the base end
    landmarks: [kkmin: -(b_length / 2 + com_lead) - com_height / cos(tip_pitch), zero: 0,
                kkmax: b_length / 2 + com_lead]
    unit: cm
    resolution: 1 mm
  comy:
    doc: >
      pos_by + kk: the height at which the vertical through the COM meets the base's line. With the base
      resting on the corner, the COM is beyond the corner exactly when this is above the top (ch)
    landmarks: [cmin: -(b_length / 2 + com_lead) - com_height / cos(tip_pitch), ch: h_step,
                cmax: h_step + reach + b_length + b_length / 2 + com_lead]
    unit: cm
    resolution: 1 mm

  kax:
    doc: "the COM's horizontal offset from the base end along the base, -(a / b_length) * sbx"
    landmarks: [kaxmin: -(b_length / 2 + com_lead), zero: 0, kaxmax: b_length / 2 + com_lead]
    unit: cm
    resolution: 1 mm
  kex:
    doc: >
      the COM's horizontal offset for its height above the base: com_height * sin(theta_b) towards the far
      end, com_height * sby / b_length facing the step and its negative facing away
    landmarks: [kexmin: -com_height, zero: 0, kexmax: com_height]
    unit: cm
    resolution: 1 mm
  kx:
    doc: kax + kex, the COM's horizontal offset from the base end
    landmarks: [kxmin: -(b_length / 2 + com_lead) - com_height, zero: 0, kxmax: b_length / 2 + com_lead + com_height]
    unit: cm
    resolution: 1 mm
  comx:
    doc: pos_bx + kx, the COM's horizontal position; beyond the step's face (cxs) it is over the top
    landmarks: [cxmin2: x0 - reach - b_length - b_length / 2 - com_lead - com_height, cxs: x_step,
                cxmax2: x_goal + reach + b_length + b_length / 2 + com_lead + com_height]
    unit: cm
    resolution: 1 mm

conditions:
  # the four supports that ask where the weight is while the base rests on the corner: of the COM, both ways
  p_base_on_corner: pos_bx <= bxs and pos_x >= xs and pos_y >= h and pos_by = by0 and (comy <= ch or comx <= cxs)
  p_cantilever: pos_by = bh and pos_bx >= bxs and c2x >= cxe and comy >= ch and comx >= cxs
  p_tips_back: pos_x <= xs and pos_bx >= bxs and pos_by >= bh and c2x >= cxe and comy >= ch and comx >= cxs
  b_on_corner_front: >-
    pos_bx <= bxs and pos_x >= xs and pos_y >= h and ((pos_by < bh and comy >= ch and comx >= cxs) or (pos_by >= bh and c2x >= cxe))

rules:
  - name: statics
    doc: where the COM is, from the base end, the pitch and the projections (comy its height test, comx its horizontal one)
    constraints:
      - "function(sby, ka)": {points: [[mL, kamax], [zero, zero], [pL, kamin]],
                              expr: "-(b_length / 2 + com_lead) * sby / b_length"}
      - "function(theta_b, ke)": {points: [[m90, kemin], [zero, zero], [p90, kemin]],
                                  expr: "-com_height * sin(theta_b) ** 2 / max(cos(theta_b), cos(tip_pitch))"}
      - sum(ka, ke, kk): [[zero, zero, zero]]
      - sum(pos_by, kk, comy): [[bh, zero, ch]]
      - "function(sbx, kax)": {points: [[mL, kaxmax], [zero, zero], [pL, kaxmin]],
                               expr: "-(b_length / 2 + com_lead) * sbx / b_length"}
      - sum(kax, kex, kx): [[zero, zero, zero]]
      - sum(pos_bx, kx, comx): [[bxs, zero, cxs]]
  - name: statics_facing_step
    when: hd = fwd
    constraints:
      - "function(sby, kex)": {points: [[mL, kexmin], [zero, zero], [pL, kexmax]], expr: "com_height * sby / b_length"}
  - name: statics_facing_away
    when: hd = rev
    constraints:
      - "function(sby, kex)": {points: [[mL, kexmax], [zero, zero], [pL, kexmin]], expr: "-com_height * sby / b_length"}

forbidden:
  - {name: tipped_over, when: "theta_b < mtip or theta_b > ptip"}
