# Pinched hemisphere with an 18 deg hole (MacNeal & Harder 1985; Belytschko et al. 1985;
# reference/benchmarks.md 1.4): R = 10, t = 0.04, E = 6.825e7, nu = 0.3, unit loads on the
# equator, outward along x and inward along y; quarter model with symmetry planes x = 0, y = 0.
# Radial displacement under the load: 0.094.
title: pinched hemisphere (linear)
solid:
  mesh: {type: hemisphere, radius: 10, thickness: 0.04, hole_angle: 18 deg,
         phi0: 0 deg, phi1: 90 deg, nmerid: ${n:16}, ncirc: ${n:16}}
  node_sets:
    - {name: anchor, select: intersection, sets: [hole, phi0, inner]}
  materials:
    - {name: shell, type: svk, youngs_modulus: 6.825e7, poisson_ratio: 0.3}
  sections:
    - {material: shell, element: ${element:solid_shell}}
  kinematics: linear
  constraints:
    - {nodes: phi0, type: symmetry, normal: y}
    - {nodes: phi1, type: symmetry, normal: x}
    - {nodes: anchor, type: fixed, components: z}
  loads:
    - {type: nodal_force, nodes: load_x, force: [0.5, 0, 0]}    # 2 nodes through the thickness
    - {type: nodal_force, nodes: load_y, force: [0, -0.5, 0]}
  analysis: {type: static, increments: 1}
  output:
    probes:
      - {name: load_x, nodes: load_x}
      - {name: load_y, nodes: load_y}
