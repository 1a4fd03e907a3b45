# Tests of the `valvesim` command line (label unit): each runs the executable through
# expect.cmake, which checks the exact exit code (0 success, 2 a user error reported by
# valvesim::Error; a crash matches neither) and what the output must say.
find_program(VALVESIM_MPIEXEC NAMES mpiexec mpirun REQUIRED)
set(expect ${CMAKE_CURRENT_SOURCE_DIR}/expect.cmake)
set(work ${CMAKE_CURRENT_BINARY_DIR})

function(valvesim_cli_test name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "" "EXPECT;ARGS")
  add_test(NAME pipeline.cli.${name}
           COMMAND ${CMAKE_COMMAND} ${arg_EXPECT} -P ${expect} -- $<TARGET_FILE:valvesim> ${arg_ARGS})
  set_tests_properties(pipeline.cli.${name} PROPERTIES LABELS unit TIMEOUT 120)
endfunction()

valvesim_cli_test(version
  EXPECT -DEXIT=0 "-DMATCH_1=^valvesim ${PROJECT_VERSION}\n$"
  ARGS --version)

valvesim_cli_test(help_lists_subcommands
  EXPECT -DEXIT=0 "-DMATCH_1=\n  verify +run a verification suite" "-DMATCH_2=\n  case +run a solver case"
         "-DMATCH_3=\n  solve +build the coupled valve-opening case" "-DMATCH_4=\n  cohort +run a cohort of patients"
  ARGS --help)

valvesim_cli_test(verify_unknown_suite
  EXPECT -DEXIT=2 "-DMATCH_1=unknown verification suite" "-DMATCH_2=nosuchsuite"
         "-DMATCH_3=use one of: solid"
  ARGS verify nosuchsuite)

valvesim_cli_test(verify_unknown_case
  EXPECT -DEXIT=2 "-DMATCH_1=no solid verification case named 'nosuchcase'"
         "-DMATCH_2=use one of: patch-membrane, "
  ARGS verify solid --case nosuchcase)

valvesim_cli_test(case_print_defaults
  EXPECT -DEXIT=0 "-DMATCH_1=\n#? *youngs_modulus: <required> +# real, Pa"
         "-DMATCH_2=\n#? *residual_tolerance: 1e-10 +#" "-DMATCH_3=\n#? *mesh: +# section, required"
         "-DMATCH_4=\n#? *preconditioner: auto +# one of"
  ARGS case --print-defaults)

valvesim_cli_test(case_without_file
  EXPECT -DEXIT=2 "-DMATCH_1=no case file given" "-DMATCH_2=--print-defaults"
  ARGS case)

valvesim_cli_test(case_missing_file
  EXPECT -DEXIT=2 "-DMATCH_1=${work}/no-such-case.yaml: cannot open the case file"
  ARGS case ${work}/no-such-case.yaml)

# A case file with one misspelt key: the error names file, line, key and the nearest key.
file(WRITE ${work}/misspelt-key.yaml
"solid:
  mesh: {type: plate, length_x: 1, length_y: 0.1, thickness: 0.01, nx: 4}
  materials:
    - {name: steel, type: svk, youngs_modulos: 2.0e11, poisson_ratio: 0.3}
  sections:
    - {material: steel}
  constraints:
    - {nodes: xmin, type: fixed}
  analysis: {type: static}
")
valvesim_cli_test(case_misspelt_key
  EXPECT -DEXIT=2 "-DMATCH_1=misspelt-key.yaml:4: .*unknown key 'youngs_modulos'"
         "-DMATCH_2=did you mean 'youngs_modulus'\\?"
  ARGS case ${work}/misspelt-key.yaml)

# --set of a parameter the case file does not declare is an error naming the declared ones.
valvesim_cli_test(case_unknown_parameter
  EXPECT -DEXIT=2 "-DMATCH_1=the case file has no parameter 'nosuch'" "-DMATCH_2=use one of: .*nx"
  ARGS case ${PROJECT_SOURCE_DIR}/data/verify/solid/sze-cantilever-shear.yaml --set nosuch=1
       --output ${work}/unused.results)

valvesim_cli_test(verify_one_case_json
  EXPECT -DEXIT=0 "-DMATCH_1=patch-membrane +sigma_x" "-DMATCH_2=solid: 3 passed, 0 failed"
         -DFILE=${work}/x.json "-DFILE_MATCH_1=\"suite\": \"solid\"" "-DFILE_MATCH_2=\"passed\": 3,"
         "-DFILE_MATCH_3=\"failed\": 0,"
  ARGS --log-level warn verify solid --case patch-membrane --json ${work}/x.json)

# Every example case file of docs/solid-case-format.md runs (see doc_examples.cmake).
add_test(NAME pipeline.docs.solid_case_examples
         COMMAND ${CMAKE_COMMAND} -DVALVESIM=$<TARGET_FILE:valvesim>
                 -DDOC=${PROJECT_SOURCE_DIR}/docs/solid-case-format.md -DWORK=${work}/doc-examples
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/doc_examples.cmake)
set_tests_properties(pipeline.docs.solid_case_examples PROPERTIES LABELS unit TIMEOUT 300)

# Every example case file of docs/fluid-case-format.md runs.
add_test(NAME pipeline.docs.fluid_case_examples
         COMMAND ${CMAKE_COMMAND} -DVALVESIM=$<TARGET_FILE:valvesim>
                 -DDOC=${PROJECT_SOURCE_DIR}/docs/fluid-case-format.md -DWORK=${work}/fluid-doc-examples
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/doc_examples.cmake)
set_tests_properties(pipeline.docs.fluid_case_examples PROPERTIES LABELS unit TIMEOUT 300)

# The fluid-structure example runs from the command line (coarse grid, two steps) and reports
# its coupling statistics.
valvesim_cli_test(case_fsi_example
  EXPECT -DEXIT=0 "-DMATCH_1=fsi: body 'plate' coupled to the solid through 225 vertices"
         "-DMATCH_2=fsi: whole run t = \\[0, 0.1\\] s: 2 steps, subiterations per step mean"
         -DFILE=${work}/fsi-example/coupling.csv "-DFILE_MATCH_1=^step,t \\[s\\],dt \\[s\\],subiterations"
  ARGS case ${PROJECT_SOURCE_DIR}/data/examples/flexible-plate-duct.yaml --set n=8 --set nz=16
       --set end_time=0.1 --output ${work}/fsi-example)

# A coupling section without a solid section, and a body taking its surface from a solid in
# a flow case without one.
file(WRITE ${work}/coupling-without-solid.yaml
"fluid:
  grid:
    x: {range: [0, 1], cells: 4}
    y: {range: [0, 1], cells: 4}
    z: {range: [0, 1], cells: 4}
  boundaries:
    xmin: {type: wall}
    xmax: {type: wall}
    ymin: {type: wall}
    ymax: {type: wall}
    zmin: {type: wall}
    zmax: {type: wall}
  time: {end_time: 0.1, time_step: 0.1}
coupling:
  body: plate
  interface: {type: mid-surface}
")
valvesim_cli_test(case_coupling_without_solid
  EXPECT -DEXIT=2 "-DMATCH_1=coupling-without-solid.yaml:14: .*a coupling section but no solid section"
         "-DMATCH_2=needs `fluid:`, `solid:` and `coupling:`"
  ARGS case ${work}/coupling-without-solid.yaml --output ${work}/unused.results)
file(WRITE ${work}/solid-surface-without-solid.yaml
"fluid:
  grid:
    x: {range: [0, 1], cells: 4}
    y: {range: [0, 1], cells: 4}
    z: {range: [0, 1], cells: 4}
  boundaries:
    xmin: {type: wall}
    xmax: {type: wall}
    ymin: {type: wall}
    ymax: {type: wall}
    zmin: {type: wall}
    zmax: {type: wall}
  bodies:
    - name: flap
      kind: thin
      surface: {type: solid}
  time: {end_time: 0.1, time_step: 0.1}
")
valvesim_cli_test(case_solid_surface_without_solid
  EXPECT -DEXIT=2 "-DMATCH_1=solid-surface-without-solid.yaml:16: .*body 'flap' takes its surface from the solid, but this is not a fluid-structure case"
         "-DMATCH_2=add `solid:` and `coupling:` sections"
  ARGS case ${work}/solid-surface-without-solid.yaml --output ${work}/unused.results)

# Every example case file of docs/fsi-case-format.md runs.
add_test(NAME pipeline.docs.fsi_case_examples
         COMMAND ${CMAKE_COMMAND} -DVALVESIM=$<TARGET_FILE:valvesim>
                 -DDOC=${PROJECT_SOURCE_DIR}/docs/fsi-case-format.md -DWORK=${work}/fsi-doc-examples
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/doc_examples.cmake)
set_tests_properties(pipeline.docs.fsi_case_examples PROPERTIES LABELS unit TIMEOUT 300)

# Progress on a terminal (docs/run.md): under a pseudo-terminal (`script`, util-linux) the
# coupled example draws the status line with simulated time, step and ETA and ends it before
# its last message; with standard output a pipe (every other test here) there is no status
# line, only the log lines ("ETA 0 s").
set(progress_cmd "$<TARGET_FILE:valvesim> case ${PROJECT_SOURCE_DIR}/data/examples/flexible-plate-duct.yaml --set n=8 --set nz=16 --set end_time=0.1 --output ${work}/progress-tty")
add_test(NAME pipeline.cli.progress_on_a_terminal
         COMMAND ${CMAKE_COMMAND} -DEXIT=0 -DFILE=${work}/progress-tty.typescript
                 "-DFILE_MATCH_1=case \\| t = 100 / 100 ms \\(100 %\\) \\| step 2 \\| dt 5.00e-02 s \\| ETA 0:00:00 \\| coupling [0-9]+ subit"
                 "-DFILE_MATCH_2=\\[2K\\[[0-9:.]+\\] [^\n]*fsi: whole run"
                 -P ${expect} -- script -qfec "${progress_cmd}" ${work}/progress-tty.typescript)
set_tests_properties(pipeline.cli.progress_on_a_terminal PROPERTIES LABELS unit TIMEOUT 120)
valvesim_cli_test(no_progress_line_off_a_terminal
  EXPECT -DEXIT=0 "-DMATCH_1=fluid: step 2 t = 0.1 s .* ETA 0 s" "-DNO_MATCH=ETA [0-9]+:[0-9][0-9]"
  ARGS case ${PROJECT_SOURCE_DIR}/data/examples/flexible-plate-duct.yaml --set n=8 --set nz=16
       --set end_time=0.1 --output ${work}/progress-pipe)

# Under mpirun the ranks' standard output is a pseudo-terminal of Open MPI's even when the
# output goes to a pipe: no status line there either.
add_test(NAME pipeline.cli.no_progress_line_under_mpirun
         COMMAND ${CMAKE_COMMAND} -DEXIT=0 "-DMATCH_1=fluid: step 2 t = 0.1 s .* ETA 0 s"
                 "-DNO_MATCH=ETA [0-9]+:[0-9][0-9]" -P ${expect} -- ${VALVESIM_MPIEXEC} -np 1
                 $<TARGET_FILE:valvesim> case ${PROJECT_SOURCE_DIR}/data/examples/flexible-plate-duct.yaml
                 --set n=8 --set nz=16 --set end_time=0.1 --output ${work}/progress-mpi)
set_tests_properties(pipeline.cli.no_progress_line_under_mpirun PROPERTIES LABELS "unit;mpi" TIMEOUT 120
  ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")

# `valvesim synth`: writes a complete patient folder; refuses to overwrite one; a misspelt
# key of the specification is named with its line and the nearest key.
valvesim_cli_test(synth_writes_patient
  EXPECT -DEXIT=0 "-DMATCH_1=synth: bav valve, 2 leaflets \\(N, RL\\)" "-DMATCH_2=wrote .*synth-bav"
         -DFILE=${work}/synth-bav/patient.yaml "-DFILE_MATCH_1=valve_type: bav"
         "-DFILE_MATCH_2=structure: leaflet-RL"
  ARGS synth ${work}/synth-bav --type bav --seed 2 --force)
valvesim_cli_test(synth_existing_folder
  EXPECT -DEXIT=2 "-DMATCH_1=the patient folder already exists" "-DMATCH_2=--force"
  ARGS synth ${PROJECT_SOURCE_DIR}/data)
file(WRITE ${work}/synth-misspelt.yaml "type: tav\nroot:\n  anulus_diameter: 23 mm\n")
valvesim_cli_test(synth_misspelt_key
  EXPECT -DEXIT=2 "-DMATCH_1=synth-misspelt.yaml:3: .*unknown key 'anulus_diameter'"
         "-DMATCH_2=did you mean 'annulus_diameter'\\?"
  ARGS synth ${work}/unused-synth --spec ${work}/synth-misspelt.yaml)
valvesim_cli_test(synth_print_defaults
  EXPECT -DEXIT=0 "-DMATCH_1=\n#? *annulus_diameter: 0.025 +# real, m" "-DMATCH_2=commissural_angle"
  ARGS synth --print-defaults)

# `valvesim preprocess` on the folder synth_writes_patient made: geometry/ with the frame
# and landmarks; and a folder without patient.yaml is an error that says how to make one.
set_tests_properties(pipeline.cli.synth_writes_patient PROPERTIES FIXTURES_SETUP synth_bav)
valvesim_cli_test(preprocess_synthetic_patient
  EXPECT -DEXIT=0 "-DMATCH_1=preprocess: leaflet-RL: spacing" "-DMATCH_2=annulus diameter 2[45]\\.[0-9]+ mm"
         -DFILE=${work}/synth-bav/geometry/frame.yaml "-DFILE_MATCH_1=commissure-N-RL"
         "-DFILE_MATCH_2=diameter: 2[45]\\."
  ARGS preprocess ${work}/synth-bav)
set_tests_properties(pipeline.cli.preprocess_synthetic_patient PROPERTIES FIXTURES_REQUIRED synth_bav
                     FIXTURES_SETUP synth_bav_geometry)

# `valvesim solve` on that patient: the generated case (--dry-run), two coupled steps of the
# valve opening into results/, and a patient without geometry/ (docs/solve.md).
valvesim_cli_test(solve_dry_run
  EXPECT -DEXIT=0 "-DMATCH_1=solve: fluid box [0-9.]+ x [0-9.]+ x [0-9.]+ mm, [0-9]+ x [0-9]+ x [0-9]+ = [0-9]+ cells"
         "-DMATCH_2=leaflets [0-9]+ nodes, [0-9]+ hexahedra" "-DMATCH_3=case written to"
         -DFILE=${work}/synth-bav/solve/case.yaml "-DFILE_MATCH_1=kind: lumen"
         "-DFILE_MATCH_2=nodes: attachment" "-DFILE_MATCH_3=path: leaflets.vtu"
  ARGS solve ${work}/synth-bav --dry-run)
valvesim_cli_test(solve_two_steps
  EXPECT -DEXIT=0 "-DMATCH_1=fsi: whole run t = \\[0, 0.001\\] s: 2 steps"
         -DFILE=${work}/synth-bav/results/coupling.csv "-DFILE_MATCH_1=^step,t \\[s\\]"
  ARGS solve ${work}/synth-bav --end-time 0.001)
set_tests_properties(pipeline.cli.solve_dry_run pipeline.cli.solve_two_steps
                     PROPERTIES FIXTURES_REQUIRED synth_bav_geometry RESOURCE_LOCK synth_bav_solve)
set_tests_properties(pipeline.cli.solve_two_steps PROPERTIES TIMEOUT 600
                     FIXTURES_SETUP synth_bav_results)
# `valvesim report` on those two steps: the metrics and the three files; before a solve, an
# error naming the missing file and the command that writes it.
valvesim_cli_test(report_after_two_steps
  EXPECT -DEXIT=0 "-DMATCH_1=report: patient 'synthetic-bav-2' \\(bav\\), 2 solid and 2 fluid outputs, 2 steps"
         "-DMATCH_2=report: goa_max = [0-9.e+-]+ cm\\^2" "-DMATCH_3=report: mean_subiterations = "
         "-DMATCH_4=report: von_mises_max_[A-Z]+_location = (belly|commissures|free-edge|raphe) at \\(-?[0-9]"
         -DFILE=${work}/synth-bav/report/report.html "-DFILE_MATCH_1=<svg" "-DFILE_MATCH_2=goa_max"
         "-DFILE_MATCH_3=axial velocity, mid-plane y = 0 .aorta up.. src=.data:image/png;base64,iVBORw0KGgo"
         "-DFILE_MATCH_4=leaflets seen from the aorta, coloured by von Mises stress. src=.data:image/png;base64,iVBORw0KGgo|leaflet images were skipped"
  ARGS report ${work}/synth-bav)
set_tests_properties(pipeline.cli.report_after_two_steps PROPERTIES
                     FIXTURES_REQUIRED "synth_bav_geometry;synth_bav_results"
                     RESOURCE_LOCK synth_bav_solve)
# `valvesim run` on a copy of the bundled TAV: the three stages (two coupled steps), then the
# same command again skips each stage (inputs unchanged), and a dry run from the solve on.
add_test(NAME pipeline.cli.run_copy_demo
         COMMAND sh -c "rm -rf '${work}/run-tav' && cp -r '${PROJECT_SOURCE_DIR}/data/patients/synthetic-tav' '${work}/run-tav'")
set_tests_properties(pipeline.cli.run_copy_demo PROPERTIES LABELS unit FIXTURES_SETUP run_tav)
valvesim_cli_test(run_two_steps
  EXPECT -DEXIT=0 "-DMATCH_1=run: \\[1/3\\] preprocess: running" "-DMATCH_2=run: \\[3/3\\] report: running"
         "-DMATCH_3=run: done; the report is .*run-tav/report/report.html"
         -DFILE=${work}/run-tav/report/metrics.json "-DFILE_MATCH_1=\"goa_max\""
  ARGS run ${work}/run-tav --end-time 0.001)
valvesim_cli_test(run_skips_unchanged_stages
  EXPECT -DEXIT=0 "-DMATCH_1=\\[1/3\\] preprocess: up to date" "-DMATCH_2=\\[2/3\\] solve: up to date"
         "-DMATCH_3=\\[3/3\\] report: up to date"
  ARGS run ${work}/run-tav --end-time 0.001)
valvesim_cli_test(run_dry_run_from_solve
  EXPECT -DEXIT=0 "-DMATCH_1=\\[1/3\\] preprocess: skipped \\(--from solve\\)"
         "-DMATCH_2=\\[2/3\\] solve: would run \\([0-9]+ cells, >= [0-9]+ steps: about [0-9]+ min on 2 ranks\\)"
         "-DMATCH_3=\\[3/3\\] report: would run"
  ARGS run ${work}/run-tav --from solve --np 2 --dry-run)
set_tests_properties(pipeline.cli.run_two_steps PROPERTIES TIMEOUT 600 FIXTURES_SETUP run_tav_done
                     FIXTURES_REQUIRED run_tav)
set_tests_properties(pipeline.cli.run_skips_unchanged_stages pipeline.cli.run_dry_run_from_solve
                     PROPERTIES FIXTURES_REQUIRED run_tav_done)
# `valvesim cohort`: two synthetic patients (one TAV, one BAV of the demo cohort) and one
# whose patient.yaml is broken, one step each: the broken one is listed with its reason, the
# others compared; --slurm writes the job array instead; a misspelt key is an error.
set(cohort_dir ${work}/cohort-test)
file(MAKE_DIRECTORY ${cohort_dir}/broken)
file(WRITE ${cohort_dir}/broken/patient.yaml "patient:\n  id: broken\n  valve_type: tav\n")
file(WRITE ${cohort_dir}/cohort.yaml
  "name: test\npatients:\n"
  "  - {synth: ${PROJECT_SOURCE_DIR}/data/cohorts/demo/tav-21mm.yaml, group: TAV}\n"
  "  - {synth: ${PROJECT_SOURCE_DIR}/data/cohorts/demo/bav-rn.yaml, group: BAV}\n"
  "  - {path: broken, group: TAV}\n")
file(WRITE ${cohort_dir}/misspelt.yaml "name: x\npatients:\n  - {path: broken, grup: TAV}\n")
valvesim_cli_test(cohort_runs_and_compares
  EXPECT -DEXIT=0 "-DMATCH_1=cohort 'test': 3 patients in 2 groups"
         "-DMATCH_2=cohort: \\[[0-9]/3\\] broken failed \\(exit status 2: .*patient.yaml.*\\); continuing"
         "-DMATCH_3=cohort: 2 of 3 patients with a report"
         -DFILE=${cohort_dir}/out/cohort.csv "-DFILE_MATCH_1=^patient,group,folder,status,reason,goa_max"
         "-DFILE_MATCH_2=\ndemo-tav-21mm,TAV,[^\n]*,ok,,[0-9.e-]+," "-DFILE_MATCH_3=\nbroken,TAV,[^\n]*,failed,"
  ARGS cohort ${cohort_dir}/cohort.yaml --end-time 0.0005 --jobs 2 --output ${cohort_dir}/out)
set_tests_properties(pipeline.cli.cohort_runs_and_compares PROPERTIES TIMEOUT 900)
valvesim_cli_test(cohort_slurm_script
  EXPECT -DEXIT=0 "-DMATCH_1=wrote .*cohort.slurm \\(3 array tasks\\)"
         -DFILE=${cohort_dir}/slurm/cohort.slurm "-DFILE_MATCH_1=#SBATCH --array=0-2"
         "-DFILE_MATCH_2=run \"\\$\\{patients\\[\\$SLURM_ARRAY_TASK_ID\\]\\}\" '--fidelity' 'preview'"
  ARGS cohort ${cohort_dir}/cohort.yaml --slurm --output ${cohort_dir}/slurm)
set_tests_properties(pipeline.cli.cohort_slurm_script PROPERTIES DEPENDS pipeline.cli.cohort_runs_and_compares)
valvesim_cli_test(cohort_misspelt_key
  EXPECT -DEXIT=2 "-DMATCH_1=misspelt.yaml:3: .*unknown key 'grup'" "-DMATCH_2=did you mean 'group'\\?"
  ARGS cohort ${cohort_dir}/misspelt.yaml)
valvesim_cli_test(report_without_results
  EXPECT -DEXIT=2 "-DMATCH_1=the report needs .*solve/case.yaml, which does not exist"
         "-DMATCH_2=run `valvesim solve PATIENT_DIR` first"
  ARGS report ${PROJECT_SOURCE_DIR}/data/patients/synthetic-bhv)
valvesim_cli_test(solve_without_geometry
  EXPECT -DEXIT=2 "-DMATCH_1=geometry/frame.yaml" "-DMATCH_2=run `valvesim preprocess PATIENT_DIR` first"
  ARGS solve ${PROJECT_SOURCE_DIR}/data/patients/synthetic-bhv)
valvesim_cli_test(preprocess_without_patient_file
  EXPECT -DEXIT=2 "-DMATCH_1=patient.yaml: the patient folder has no patient.yaml" "-DMATCH_2=valvesim synth"
  ARGS preprocess ${work})
