# Demo cohort (data/cohorts/demo.yaml): a small tricuspid valve, symmetric cusps.
type: tav
id: demo-tav-21mm
seed: 11
root: {annulus_diameter: 21 mm}
