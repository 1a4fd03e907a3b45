# Synthetic patient written by valvesim 0.1.0 (`valvesim synth`, seed 1); its ground truth is in truth/.
patient:
  id: synthetic-tav-1
  valve_type: tav
  unit: mm
  leaflets: [R, L, N]
pointcloud:
  - file: pointcloud/points.csv
    labels:
      - {value: 0, structure: root}
      - {value: 1, structure: leaflet-R}
      - {value: 2, structure: leaflet-L}
      - {value: 3, structure: leaflet-N}
mesh:
  leaflet_thicknesses: [0.4 mm, 0.4 mm, 0.4 mm]
