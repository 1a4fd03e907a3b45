# Demo cohort: bicuspid of the two-sinus type (no raphe), 26 mm.
type: bav
id: demo-bav-two-sinus
seed: 23
root: {annulus_diameter: 26 mm}
leaflets:
  bav: {type: two-sinus, commissural_angle: 180 deg, raphe: {present: false}}
