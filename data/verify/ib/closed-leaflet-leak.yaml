# A thin curved leaflet (leaflet.stl: a cylindrical shell patch of radius 1 about the axis
# x = 0.3, y = 0 along z, for |theta| <= 0.7 and |z| <= 0.6, bulging downstream to x = 1.3,
# reaching beyond the walls; numerical thickness two cells) spans a square duct (1 x 1, length 2) between fixed pressures 1 Pa and
# 0; rho = 1, mu = 1. open-duct.yaml is the same duct without it. A closed leaflet must pass
# no flow, and carry the pressure difference.
title: Closed thin leaflet across a duct
fluid:
  grid:
    x: {range: [0, 2], cells: ${nx:32}}
    y: {range: [-0.5, 0.5], cells: ${n:16}}
    z: {range: [-0.5, 0.5], cells: ${n:16}}
  fluid: {density: 1, viscosity: 1}
  boundaries:
    xmin: {type: pressure, pressure: "1"}
    xmax: {type: pressure, pressure: "0"}
    ymin: {type: wall}
    ymax: {type: wall}
    zmin: {type: wall}
    zmax: {type: wall}
  bodies:
    - name: leaflet
      kind: thin
      surface: {type: file, path: "${leaflet:leaflet.stl}"}
  time: {end_time: ${end_time:10}, time_step: 0.05, steady_tolerance: 1e-6,
         reference_velocity: 0.01}
  solver:
    poisson: {preconditioner: boomeramg}
  output: {log_interval: 100}
