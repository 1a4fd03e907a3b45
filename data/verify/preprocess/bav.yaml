# Synthetic patient for `valvesim verify preprocess` (issue 6): noise sigma 0.3 mm, spacing
# 0.5 mm, 2 % outliers, one missing patch, a random pose. The seed is set by the suite.
type: bav
leaflets:
  bav: {type: fused, fusion: R-L, raphe: {present: true}}   # type 1 R-L with raphe
cloud:
  spacing: 0.5 mm
  noise_sigma: 0.3 mm
  outlier_fraction: 0.02
  missing_patches: 1
  missing_patch_radius: 2.5 mm
  pose: {mode: random, max_translation: 50 mm}
