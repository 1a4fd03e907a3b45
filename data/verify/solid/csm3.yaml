# Turek & Hron (2006) CSM3: the bar of csm1.yaml released from rest under gravity, transient
# (reference/benchmarks.md 4.1): ux = -14.305e-3 +- 14.305e-3 [1.0995 Hz],
# uy = -63.607e-3 +- 65.160e-3 [1.0995 Hz] at point A. Trapezoidal rule (no numerical damping).
title: Turek-Hron CSM3
solid:
  mesh: {type: plate, length_x: 0.35101020514433644, length_y: 0.02, thickness: 0.02,
         nx: ${nx:40}, ny: 1, nz: ${nz:2}, origin: [0.24898979485566356, 0, 0.2]}
  node_sets:
    - {name: everything, select: box, min: [0, -1, -1], max: [1, 1, 1]}
  materials:
    - {name: bar, type: svk, youngs_modulus: 1.4e6, poisson_ratio: 0.4, density: 1000}
  sections:
    - {material: bar, element: ${element:solid_shell}}
  constraints:
    - {nodes: xmin, type: fixed}
    - {nodes: everything, type: fixed, components: y}
  loads:
    - {type: body_force, acceleration: [0, 0, -2.0]}
  analysis: {type: dynamic, scheme: newmark, beta: 0.25, gamma: 0.5,
             time_step: ${dt:0.005}, end_time: ${end_time:4.0}}
  output:
    interval: ${interval:0}
    probes:
      - {name: A, nodes: xmax}
