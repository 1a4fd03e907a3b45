# Flow through a rigid valve-like geometry: a straight root (a vessel lumen of radius 12 mm
# along x, cut by the inlet and outlet faces) with three fixed, partly open thin leaflets
# (rigid-valve-leaflets.stl: conical shell segments from the wall to 45 % of the radius,
# 8 mm downstream) -- a stenotic orifice. Blood-like fluid, steady inflow of 1.5 l/min with a
# parabolic profile. Open fluid.xdmf (flow, level_set) and body_leaflets.pvd (tractions) in
# ParaView; bodies.csv holds the force on the leaflets. `--set n=...` refines the grid.
title: Rigid valve-like geometry in a straight root
fluid:
  grid:
    x: {range: [-0.02, 0.06], cells: ${nx:64}}
    y: {range: [-0.0135, 0.0135], cells: ${n:24}}
    z: {range: [-0.0135, 0.0135], cells: ${n:24}}
  fluid: {density: 1060, viscosity: 3.5e-3}
  boundaries:
    xmin: {type: inlet, profile: parabolic, flow_rate: "${flow_rate:2.5e-5}"}
    xmax: {type: convective}
    ymin: {type: wall}
    ymax: {type: wall}
    zmin: {type: wall}
    zmax: {type: wall}
  bodies:
    - name: root
      kind: lumen
      surface: {type: tube, base: [-0.04, 0, 0], axis: [1, 0, 0], radius: 0.012, length: 0.12,
                segments: 256, rings: 24}
      output: {surfaces: false, loads: false}
    - name: leaflets
      kind: thin
      surface: {type: file, path: rigid-valve-leaflets.stl}
  time: {end_time: ${end_time:0.05}, cfl: 0.5, initial_time_step: 1e-4, max_time_step: 1e-3}
  solver:
    poisson: {preconditioner: boomeramg}
  output:
    interval: ${interval:0.01}
    log_interval: 20
    probes:
      - {name: jet, point: [0.012, 0, 0]}
