# Bending patch test on a distorted mesh (MacNeal & Harder 1985; reference/benchmarks.md 1.1).
# Kirchhoff field w = 1e-3 (x^2 + xy + y^2)/2 imposed on the boundary nodes (u = -z w_x,
# v = -z w_y, w) gives Mx = My = 1.111e-7, Mxy = 3.333e-8 (D = E t^3 / 12 (1 - nu^2)).
title: bending patch test, distorted 5-element patch
solid:
  mesh:
    type: extruded_quads
    points: [0, 0,  0.24, 0,  0.24, 0.12,  0, 0.12,  0.04, 0.02,  0.18, 0.03,  0.16, 0.08,  0.08, 0.08]
    quads: [0, 1, 5, 4,  1, 2, 6, 5,  2, 3, 7, 6,  3, 0, 4, 7,  4, 5, 6, 7]
    thickness: 0.001
  materials:
    - {name: plate, type: svk, youngs_modulus: 1.0e6, poisson_ratio: 0.25}
  sections:
    - {material: plate, element: ${element:solid_shell}}
  kinematics: linear
  constraints:
    - nodes: boundary
      type: displacement
      components: xyz
      value: ["-z*1e-3*(x + y/2)", "-z*1e-3*(y + x/2)", "1e-3*(x^2 + x*y + y^2)/2"]
  analysis: {type: static, increments: 1}
