# A sphere (radius 0.25, a closed solid body) in water at rest in a closed box under gravity
# g = 9.81 m/s^2 along -z; started with zero pressure. Archimedes: the fluid pushes the body
# up with rho g V.
title: Buoyancy of an immersed sphere
fluid:
  grid:
    x: {range: [0, 1], cells: ${n:32}}
    y: {range: [0, 1], cells: ${n:32}}
    z: {range: [0, 1], cells: ${n:32}}
  fluid: {density: 1000, viscosity: 1e-3}
  boundaries:
    xmin: {type: wall}
    xmax: {type: wall}
    ymin: {type: wall}
    ymax: {type: wall}
    zmin: {type: wall}
    zmax: {type: wall}
  body_force: {z: "-9.81"}
  bodies:
    - name: sphere
      kind: solid
      surface: {type: sphere, center: [0.5, 0.5, 0.5], radius: 0.25, subdivisions: 5}
  time: {end_time: ${end_time:0.5}, time_step: 0.01}
  solver:
    # The fluid stays at rest: the Poisson right-hand side is round-off, so an absolute
    # tolerance ends the solve there.
    poisson: {preconditioner: boomeramg, atol: 1e-12}
  output: {log_interval: 10}
