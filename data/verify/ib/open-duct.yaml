# The duct of closed-leaflet-leak.yaml without the leaflet: the open-duct flow at the same
# pressure difference.
title: Open duct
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
  time: {end_time: ${end_time:10}, time_step: 0.05, steady_tolerance: 1e-6,
         reference_velocity: 0.01}
  solver:
    poisson: {preconditioner: boomeramg}
  output: {log_interval: 100}
