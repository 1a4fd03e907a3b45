# First bending frequency of a slender cantilever (Euler-Bernoulli: f1 = 1.8751^2 / (2 pi L^2)
# sqrt(E I / (rho A))): L = 1, b = 0.1, h = 0.01 (L/h = 100), E = 1e7, nu = 0, rho = 1000.
title: cantilever natural frequencies
solid:
  mesh: {type: plate, length_x: 1.0, length_y: 0.1, thickness: 0.01, nx: ${nx:40}, ny: 1}
  materials:
    - {name: beam, type: svk, youngs_modulus: 1.0e7, poisson_ratio: 0.0, density: 1000}
  sections:
    - {material: beam, element: ${element:solid_shell}}
  constraints:
    - {nodes: xmin, type: fixed}
  analysis: {type: modal, modes: 4}
