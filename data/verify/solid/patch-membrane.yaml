# Membrane patch test on a distorted mesh (MacNeal & Harder 1985; reference/benchmarks.md 1.1).
# Boundary displacements u = 1e-3 (x + y/2), v = 1e-3 (y + x/2) give eps_x = eps_y = gamma_xy
# = 1e-3, sigma_x = sigma_y = 1333.33, tau_xy = 400 everywhere (plane stress, E = 1e6, nu = 0.25).
title: membrane patch test, distorted 5-element patch
solid:
  mesh:
    type: extruded_quads
    points: [0, 0,  0.24, 0,  0.24, 0.12,  0, 0.12,  0.04, 0.02,  0.18, 0.03,  0.16, 0.08,  0.08, 0.08]
    quads: [0, 1, 5, 4,  1, 2, 6, 5,  2, 3, 7, 6,  3, 0, 4, 7,  4, 5, 6, 7]
    thickness: 0.001
  node_sets:
    - {name: outer_bottom, select: ids, ids: [0, 1, 2, 3]}
  materials:
    - {name: plate, type: svk, youngs_modulus: 1.0e6, poisson_ratio: 0.25}
  sections:
    - {material: plate, element: ${element:solid_shell}}
  kinematics: linear
  constraints:
    - {nodes: boundary, type: displacement, components: xy, value: ["1e-3*(x + y/2)", "1e-3*(y + x/2)", "0"]}
    - {nodes: outer_bottom, type: fixed, components: z}
  analysis: {type: static, increments: 1}
