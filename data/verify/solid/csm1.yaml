# Turek & Hron (2006) CSM1: the elastic bar of the FSI benchmark under gravity, steady
# (reference/benchmarks.md 4.1). Bar from the cylinder (x = 0.2 + sqrt(0.05^2 - 0.01^2)) to
# x = 0.6, height h = 0.02 centred on 0.2, St Venant-Kirchhoff rho = 1000, nu = 0.4,
# mu = 0.5e6 (E = 2 mu (1 + nu) = 1.4e6), g = 2 downwards, plane strain. The bar's height is the
# shell thickness (z here), the out-of-plane direction y is held (plane strain).
# Point A = tip at mid-height: ux = -7.187e-3, uy = -66.10e-3.
title: Turek-Hron CSM1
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
  analysis: {type: static, increments: ${increments:10}}
  output:
    probes:
      - {name: A, nodes: xmax}
