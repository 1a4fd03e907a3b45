# Slit annular plate under a line load at the free slit edge (Sze, Liu & Lo 2004;
# reference/benchmarks.md 1.3): Ri = 6, Ro = 10, h = 0.03, E = 21e6, nu = 0, Pmax = 0.8 per
# unit length (traction 0.8 / h on the slit face), 10 x 80 mesh; the other slit edge is clamped.
# A: inner radius, B: outer radius, both on the loaded edge.
title: Sze slit annular plate
solid:
  mesh: {type: annular_plate, inner_radius: 6, outer_radius: 10, thickness: 0.03,
         nr: ${nr:10}, ntheta: ${ntheta:80}}
  node_sets:
    - {name: A, select: intersection, sets: [theta1, inner]}
    - {name: B, select: intersection, sets: [theta1, outer]}
  materials:
    - {name: plate, type: svk, youngs_modulus: 21.0e6, poisson_ratio: 0.0}
  sections:
    - {material: plate, element: ${element:solid_shell}}
  constraints:
    - {nodes: theta0, type: fixed}
  loads:
    - {type: traction, faces: theta1, value: [0, 0, 26.666666666666668]}
  analysis: {type: static, increments: ${increments:40}, report_at: [0.25, 0.5]}
  output:
    probes:
      - {name: A, nodes: A}
      - {name: B, nodes: B}
