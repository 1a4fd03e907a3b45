# Cantilever under end shear, geometrically nonlinear (Sze, Liu & Lo 2004, Finite Elem. Anal.
# Des. 40:1551; reference/benchmarks.md 1.3): L = 10, b = 1, h = 0.1, E = 1.2e6, nu = 0,
# Pmax = 4 as a dead traction P / (b h) on the tip face; 16 x 1 mesh.
title: Sze cantilever, end shear
solid:
  mesh: {type: plate, length_x: 10, length_y: 1, thickness: 0.1, nx: ${nx:16}, ny: 1}
  materials:
    - {name: strip, type: svk, youngs_modulus: 1.2e6, poisson_ratio: 0.0}
  sections:
    - {material: strip, element: ${element:solid_shell}}
  constraints:
    - {nodes: xmin, type: fixed}
  loads:
    - {type: traction, faces: xmax, value: [0, 0, 40.0]}
  analysis: {type: static, increments: ${increments:20}, report_at: [0.25, 0.5, 0.75]}
  output:
    probes:
      - {name: tip, nodes: xmax}
