# Distorted-mesh cantilever (Simo & Rifai 1990, IJNME 29:1595; reference/benchmarks.md 1.2).
# 10 x 2 beam, unit thickness, two elements whose shared edge runs from (5 - a, 0) to (5 + a, 2);
# end couple M = 2000 as nodal forces -+1000 at the top/bottom tip nodes. Exact tip deflection
# M L^2 / (2 E I) = 100 (plane stress, E = 1500, nu = 0.25).
title: Simo-Rifai distorted cantilever
solid:
  mesh:
    type: extruded_quads
    points: [0, 0,  ${x_bottom:5}, 0,  10, 0,  0, 2,  ${x_top:5}, 2,  10, 2]
    quads: [0, 1, 4, 3,  1, 2, 5, 4]
    thickness: 1.0
  node_sets:
    - {name: left, select: plane, point: [0, 0, 0], normal: [1, 0, 0]}
    - {name: left_bottom, select: box, min: [0, 0, -1], max: [0, 0, 1]}
    - {name: bottom_face, select: plane, point: [0, 0, -0.5], normal: [0, 0, 1]}
    - {name: tip, select: plane, point: [10, 0, 0], normal: [1, 0, 0]}
    - {name: tip_top, select: box, min: [10, 2, -1], max: [10, 2, 1]}
    - {name: tip_bottom, select: box, min: [10, 0, -1], max: [10, 0, 1]}
  materials:
    - {name: beam, type: svk, youngs_modulus: 1500, poisson_ratio: 0.25}
  sections:
    - {material: beam, element: ${element:solid_shell}}
  kinematics: linear
  constraints:
    - {nodes: left, type: fixed, components: x}
    - {nodes: left_bottom, type: fixed, components: y}
    - {nodes: bottom_face, type: fixed, components: z}
  loads:
    - {type: nodal_force, nodes: tip_top, force: [-500, 0, 0]}      # two nodes through the thickness
    - {type: nodal_force, nodes: tip_bottom, force: [500, 0, 0]}
  analysis: {type: static, increments: 1}
  output:
    probes:
      - {name: tip, nodes: tip}
