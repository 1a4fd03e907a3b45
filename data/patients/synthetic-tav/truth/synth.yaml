# Resolved configuration of <defaults> (with the command line): input and defaults, values in SI units.
type: tav
id: ""
seed: 1
root:
  annulus_diameter: 0.025                 # m
  stj_ratio: 1.1
  sinus_ratio: 1.4
  commissure_height_ratio: 1.4
  sinus_peak_height_ratio: 0.9
  inlet_length: 0.008                     # m
  outlet_length: 0.012                    # m
leaflets:
  thickness: 0.0004                       # m
  # thicknesses: <optional, not given>
  free_edge_angle: 0.5934119456780721     # rad
  # free_edge_length: <optional, not given>
  bottom_angle: 0.3490658503988659        # rad
  # gap: <optional, not given>
  fillet_radius: 0.002                    # m
  cusp_angles: [2.0943951023931953, 2.0943951023931953, 2.0943951023931953]  # rad
  bav:
    type: fused
    fusion: R-L
    commissural_angle: 2.792526803190927  # rad
    fused_commissure_height_ratio: 0.5
    raphe:
      present: true
      length_fraction: 0.6
      height: 0.0004                      # m
      width: 0.0015                       # m
cloud:
  spacing: 0.0005                         # m
  noise_sigma: 0.0003                     # m
  outlier_fraction: 0.02
  missing_patches: 1
  missing_patch_radius: 0.0025            # m
  format: ply
  pose:
    mode: random
    max_translation: 0.05                 # m
    axis: [0, 0, 1]
    angle: 0                              # rad
    translation: [0, 0, 0]                # m
