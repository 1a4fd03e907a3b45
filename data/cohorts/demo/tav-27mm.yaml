# Demo cohort: a large tricuspid valve, thicker leaflets.
type: tav
id: demo-tav-27mm
seed: 13
root: {annulus_diameter: 27 mm}
leaflets: {thickness: 0.45 mm}
