# Large-amplitude free swing of the cantilever of cantilever-frequency.yaml: released with an
# initial velocity in the first-mode-like shape w' = v0 (x/L)^2 (tip swing ~30 % of L), or in
# a short-wave shape sin(k pi x / L) that excites the highest modes of the mesh. Total energy
# (kinetic + strain) is conserved by the trapezoidal rule and dissipated in the high modes by
# generalised-alpha with rho_inf < 1 (Chung & Hulbert 1993).
title: cantilever free swing
solid:
  mesh: {type: plate, length_x: 1.0, length_y: 0.1, thickness: 0.01, nx: ${nx:20}, ny: 1}
  materials:
    - {name: beam, type: svk, youngs_modulus: 1.0e7, poisson_ratio: 0.0, density: 1000}
  sections:
    - {material: beam, element: solid_shell}
  constraints:
    - {nodes: xmin, type: fixed}
  analysis:
    type: dynamic
    scheme: ${scheme:newmark}
    rho_inf: ${rho_inf:0.5}
    time_step: ${dt:0.005}
    end_time: ${end_time:5.0}
    initial_velocity: ["0", "0", "${velocity:0.3*x^2}"]
  output:
    interval: ${interval:0}
    probes:
      - {name: tip, nodes: xmax}
