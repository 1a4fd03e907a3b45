# Thin cantilever at leaflet aspect ratio: L = 15 mm, t = 0.2 mm (L/t = 75), one solid-shell
# element through the thickness, tip load P = 1e-5 N as a traction P / (b t) on the tip face.
# Linear Euler-Bernoulli tip deflection P L^3 / (3 E I) = 16.875 mm (shear adds 0.6 (t/L)^2).
title: thin cantilever, aspect ratio 75
solid:
  mesh: {type: plate, length_x: 15 mm, length_y: 1 mm, thickness: 0.2 mm, nx: ${nx:10}, ny: 1}
  materials:
    - {name: leaflet, type: svk, youngs_modulus: 1 MPa, poisson_ratio: 0.0, density: 1000}
  sections:
    - {material: leaflet, element: ${element:solid_shell}}
  kinematics: linear
  constraints:
    - {nodes: xmin, type: fixed}
  loads:
    - {type: traction, faces: xmax, value: [0, 0, 50 Pa]}
  analysis: {type: static, increments: 1}
  output:
    probes:
      - {name: tip, nodes: xmax}
