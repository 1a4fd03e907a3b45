# Demo cohort: a mid-size tricuspid valve with a larger right cusp.
type: tav
id: demo-tav-24mm
seed: 12
root: {annulus_diameter: 24 mm}
leaflets: {cusp_angles: [130 deg, 115 deg, 115 deg]}
