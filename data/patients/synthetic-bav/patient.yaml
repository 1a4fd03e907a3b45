# Synthetic patient written by valvesim 0.1.0 (`valvesim synth`, seed 1); its ground truth is in truth/.
patient:
  id: synthetic-bav-1
  valve_type: bav
  unit: mm
  leaflets: [N, RL]
pointcloud:
  - file: pointcloud/points.ply
    labels:
      - {value: 0, structure: root}
      - {value: 1, structure: leaflet-N}
      - {value: 2, structure: leaflet-RL}
mesh:
  leaflet_thicknesses: [0.4 mm, 0.4 mm]
