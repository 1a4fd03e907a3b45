# Cantilever rolled up into a full circle by an end moment (Sze, Liu & Lo 2004;
# reference/benchmarks.md 1.3): L = 12, b = 1, h = 0.1, E = 1.2e6, nu = 0,
# Mmax = 2 pi E I / L. The moment is a follower pressure p = -(M / I) z on the tip face (a
# linear normal stress that follows the rotating section), value = Mmax / I = 2 pi E / L.
title: Sze cantilever, end moment (roll-up)
solid:
  mesh: {type: plate, length_x: 12, length_y: 1, thickness: 0.1, nx: ${nx:32}, ny: 1}
  materials:
    - {name: strip, type: svk, youngs_modulus: 1.2e6, poisson_ratio: 0.0}
  sections:
    - {material: strip, element: ${element:solid_shell}}
  constraints:
    - {nodes: xmin, type: fixed}
  loads:
    - {type: pressure, faces: xmax, value: 628318.5307179586, distribution: "z", follower: true}
  analysis: {type: static, increments: ${increments:20}, report_at: [0.25, 0.5, 0.75]}
  output:
    probes:
      - {name: tip, nodes: xmax}
