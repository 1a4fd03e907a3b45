# Demo cohort: bicuspid, R-N fusion without a raphe, asymmetric.
type: bav
id: demo-bav-rn
seed: 22
root: {annulus_diameter: 23 mm}
leaflets:
  bav: {type: fused, fusion: R-N, commissural_angle: 150 deg, raphe: {present: false}}
