# Homogeneous equibiaxial stretch of a Fung block (thesis eq. 24-26): lambda_1 = lambda_2 =
# 1 + ${stretch:0.2}, the normal face traction-free; reference from the closed form with S33 = 0.
title: Fung block, equibiaxial stretch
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
    - {nodes: ymax, type: displacement, components: y, value: ["0", "${stretch:0.2}*1e-3*t", "0"]}
  analysis: {type: static, increments: 5}
  output:
    probes:
      - {name: top, nodes: top}
