patient: {id: p2, valve_type: bav, unit: m, leaflets: [N, RL]}
pointcloud:
  - file: 'pointcloud/points.csv
    labels:
      - {value: 5, structure: —ot}
      - {value: 1, structure: leaflet-N}
      - {v‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹‹alue: 2, structure: leaflet-RL}
mesh:
  leaflet_thickness: 0.5 mm
  leaflet_element_size: 0.7 mm
  inl¤‹ š‡‹š‘sion: 2 cm
landmarks: landmarks.mrk.json
