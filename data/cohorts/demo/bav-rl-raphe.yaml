# Demo cohort: bicuspid, R-L fusion with a raphe (Sievers type 1, the commonest), symmetric.
type: bav
id: demo-bav-rl-raphe
seed: 21
root: {annulus_diameter: 25 mm}
leaflets:
  bav: {type: fused, fusion: R-L, commissural_angle: 165 deg, raphe: {present: true}}
