# Steady Poiseuille flow through an immersed circular pipe (a vessel lumen, radius R = 0.5)
# along x, whose lumen is cut by the inlet (xmin) and outlet (xmax) faces; fixed pressures
# 32 Pa and 0 over the length L = 2, rho = 1, mu = 1. Exact (Hagen-Poiseuille):
# u(r) = G (R^2 - r^2) / (4 mu), G = 16 Pa/m, centreline 1 m/s, Q = pi G R^4 / (8 mu).
# 16 cells per diameter.
title: Poiseuille flow through an immersed pipe cut by the box faces
fluid:
  grid:
    x: {range: [0, 2], cells: 32}
    y: {range: [-0.6875, 0.6875], cells: 22}
    z: {range: [-0.6875, 0.6875], cells: 22}
  fluid: {density: 1, viscosity: 1}
  boundaries:
    xmin: {type: pressure, pressure: "32"}
    xmax: {type: pressure, pressure: "0"}
    ymin: {type: wall}
    ymax: {type: wall}
    zmin: {type: wall}
    zmax: {type: wall}
  bodies:
    - name: pipe
      kind: lumen
      surface: {type: tube, base: [-1, 0, 0], axis: [1, 0, 0], radius: 0.5, length: 4,
                segments: 256, rings: 8}
  time: {end_time: 20, time_step: 0.03125, steady_tolerance: 1e-5, reference_velocity: 1}
  solver:
    poisson: {preconditioner: boomeramg}
  output:
    log_interval: 100
    probes:
      - {name: centre, point: [1, 0, 0]}
