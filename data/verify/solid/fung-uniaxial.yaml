# Homogeneous uniaxial stretch of a Fung block (thesis eq. 24-26): lambda_1 = 1 + ${stretch:0.2} along
# the fibre, lateral faces traction-free (symmetry on x = 0, y = 0, z = 0). The reference is
# the closed form S = c exp(Q) dQ/dE / 2 + kappa/2 (J^2 - 1) C^-1 with the lateral stretches
# solved from S22 = S33 = 0. Coefficients are test values of the size of pericardium fits.
title: Fung block, uniaxial stretch
solid:
  mesh: {type: plate, length_x: 1 mm, length_y: 1 mm, thickness: 1 mm, nx: 1, ny: 1,
         origin: [0, 0, 0.5 mm]}
  materials:
    - {name: tissue, type: fung, c: 5 kPa, bulk_modulus: 200 kPa,
       E11E11: 60, E22E22: 25, E33E33: 10, E11E22: 12, E12E12: 12, E13E13: 8, E23E23: 8,
       E11E33: 2, E22E33: 1}
  sections:
    - {material: tissue, element: ${element:hex8_eas}, fibre: {rule: constant, direction: [1, 0, 0]}}
  constraints:
    - {nodes: xmin, type: symmetry, normal: x}
    - {nodes: ymin, type: symmetry, normal: y}
    - {nodes: bottom, type: symmetry, normal: z}
    - {nodes: xmax, type: displacement, components: x, value: ["${stretch:0.2}*1e-3*t", "0", "0"]}
  analysis: {type: static, increments: 5}
  output:
    probes:
      - {name: xmax, nodes: xmax}
      - {name: ymax, nodes: ymax}
      - {name: top, nodes: top}
