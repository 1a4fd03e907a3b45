patient:
  id: "p3"
  valve_type: bhv
  unit: mm
  leaflets: [A, B, C]
pointcloud:
  - {file: pointcloud/points.csv, structure: root}
