# Bad input and faults (label robustness): each test feeds the `valvesim` command one
# defective input (make_inputs.sh derives them from the bundled TAV patient and a solid
# case) and checks, through tests/pipeline/expect.cmake, that it exits with 2 (a crash or
# an internal error, exit 3, fails), that the message names the file and the line or field,
# says what is wrong and how to fix it, and that no output that looks complete (nor a
# temporary leftover) is there afterwards.
set(expect ${PROJECT_SOURCE_DIR}/tests/pipeline/expect.cmake)
# Timeouts are for the release build; the debug-asan preset scales them (-O0 under the
# sanitizers runs 5-20 times slower).
set(VALVESIM_TEST_TIMEOUT_SCALE 1 CACHE STRING "factor on the robustness tests' timeouts")
function(robustness_timeout seconds out)
  math(EXPR scaled "${seconds} * ${VALVESIM_TEST_TIMEOUT_SCALE}")
  set(${out} ${scaled} PARENT_SCOPE)
endfunction()
robustness_timeout(120 short)
robustness_timeout(300 long)
set(in ${CMAKE_CURRENT_BINARY_DIR}/inputs)
find_program(VALVESIM_MPIEXEC NAMES mpiexec mpirun REQUIRED)

add_test(NAME robustness.make_inputs
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/make_inputs.sh ${in} ${PROJECT_SOURCE_DIR})
set_tests_properties(robustness.make_inputs PROPERTIES LABELS robustness FIXTURES_SETUP bad_inputs
                                                        TIMEOUT ${short})

# bad_input(NAME [EXIT code] EXPECT <-D...> ARGS <valvesim arguments>)
function(bad_input name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "" "EXIT" "EXPECT;ARGS")
  if(NOT arg_EXIT)
    set(arg_EXIT 2)
  endif()
  add_test(NAME robustness.${name}
           COMMAND ${CMAKE_COMMAND} -DEXIT=${arg_EXIT} ${arg_EXPECT} -P ${expect} --
                   $<TARGET_FILE:valvesim> --log-level warn ${arg_ARGS})
  set_tests_properties(robustness.${name} PROPERTIES LABELS robustness FIXTURES_REQUIRED bad_inputs
                                                      TIMEOUT ${short})
endfunction()

# bad_patient(NAME <regex> [<regex> [<regex>]]): `valvesim preprocess` of inputs/NAME fails
# with messages matching the regexes and leaves no geometry/ (nor geometry.tmp-*).
function(bad_patient name)
  set(matches "")
  set(n 0)
  foreach(m ${ARGN})
    math(EXPR n "${n} + 1")
    list(APPEND matches "-DMATCH_${n}=${m}")
  endforeach()
  bad_input(${name} EXPECT ${matches} "-DABSENT=${in}/${name}/geometry*"
            ARGS preprocess ${in}/${name})
endfunction()

# --- point clouds --------------------------------------------------------------------------
bad_patient(ply-empty "ply-empty/pointcloud/points.ply: the file is empty" "Fix: export the cloud again")
bad_patient(ply-truncated "points.ply:[0-9]+: .*the file ends inside vertex [0-9]+ of the 17089 the header announces \\(truncated\\)")
bad_patient(ply-garbage "points.ply: does not start with the line 'ply': not a PLY file")
bad_patient(ply-binary-body "points.ply: the header announces 17089 vertices of 28 bytes each, but 1000 bytes follow the header \\(truncated\\)")
bad_patient(ply-nan "points.ply:30: .*has a non-finite value 'nan'" "Fix: fix or remove this vertex")
bad_patient(ply-inf "points.ply:30: .*has a non-finite value 'inf'")
bad_patient(ply-no-label "points.ply: has no label property or column, but patient.yaml lists labels"
            "give `structure:` instead of `labels:`")
bad_patient(csv-nan "points.csv:51: .*has a non-finite coordinate" "Fix: fix or remove this point")
bad_patient(csv-inf "points.csv:51: value '-inf .*has a non-finite coordinate")
bad_patient(csv-malformed "points.csv:121: .*'12.3abc' is not a number")
bad_patient(csv-short-line "points.csv:78: .*has 2 values, the file's lines have 4")
bad_patient(csv-fractional-label "points.csv:10: field 'label'.*expects an integer label, found '1.5'")
bad_patient(csv-too-few-points "patient.yaml: field 'root': has 30 points left after reading, fewer than the 100 a surface fit needs")
bad_patient(csv-no-z-column "points.csv:1: .*the header names no x, y and z columns")
bad_patient(xyz-two-columns "points.xyz:1: .*expects x, y, z and optionally a label per line, found 2 values")
bad_patient(units-metres-as-mm "field 'patient.unit' = mm: .*the coordinates look like metres" "set patient.unit: m")
bad_patient(units-mm-as-metres "field 'patient.unit' = m: .*look like micrometres or mm declared as metres")
bad_patient(label-missing "no points of structure 'leaflet-N' in the patient's clouds")
bad_patient(label-undeclared "points.csv: holds label values that patient.yaml does not declare: 7")
bad_patient(cloud-missing-file "patient.yaml:8: field 'pointcloud\\[0\\].file' = pointcloud/nosuch.ply: the point-cloud file .* does not exist")
bad_patient(cloud-unknown-extension "points.pts: unknown point-cloud format '.pts'" "use a .ply, .csv")
bad_patient(stl-truncated "root.stl: binary STL: the header announces 100 triangles, which need 84 \\+ 50 x 100 = 5084 bytes, but the file has 584")
bad_patient(vtp-broken "points.vtp: cannot read the file as VTK XML")

# --- patient.yaml --------------------------------------------------------------------------
bad_patient(yaml-empty "yaml-empty/patient.yaml:1: field 'patient': missing required key 'patient'")
bad_patient(yaml-syntax "patient.yaml:7: YAML syntax error" "an unclosed bracket")
bad_patient(yaml-unknown-key "patient.yaml:6: field 'patient.leaflet' .*unknown key 'leaflet'" "did you mean 'leaflets'\\?")
bad_patient(yaml-valve-type "patient.yaml:4: field 'patient.valve_type' = quadricuspid" "Choose one of: tav, bav, bhv")
bad_patient(yaml-leaflet-count "patient.yaml:6: field 'patient.leaflets' = \\[R, L, N\\]: a bav valve has 2 leaflets")
bad_patient(yaml-solve-fidelity "patient.yaml:17: field 'solve.fidelity' = ultra" "Choose one of: preview, standard, fine")
bad_patient(yaml-solve-flow "patient.yaml:17: field 'solve.peak_flow' = -5 ml/s")
bad_patient(yaml-negative-thickness "patient.yaml:15: field 'mesh.leaflet_thickness' = -0.4 mm: is out of range")
bad_patient(yaml-thickness-count "patient.yaml:15: .*has 2 values for 3 leaflets")
bad_patient(yaml-bare-number "patient.yaml:15: field 'mesh.leaflet_element_size' = 0.8: is out of range \\[0.0001, 0.005\\] m")
bad_patient(yaml-unknown-unit "patient.yaml:15: field 'mesh.inlet_extension' = 25 furlongs: .*unknown unit 'furlongs'")
bad_patient(yaml-wrong-type "patient.yaml:15: field 'mesh.root_element_size' .*expects a number in m \\(length\\), not a list")
bad_patient(yaml-label-twice "patient.yaml:13: .*label value 2 is given twice")
bad_patient(yaml-bad-structure "patient.yaml:13: .*unknown structure 'leaflet-X'" "use one of: leaflet-L, leaflet-N, leaflet-R, root")
bad_patient(yaml-no-id "patient.yaml:2: field 'patient.id': missing required key 'id'")
bad_patient(landmarks-missing "patient.yaml:16: field 'landmarks' = nosuch.mrk.json: the landmarks file .* does not exist")
bad_patient(landmarks-broken "landmarks.mrk.json:1: the landmarks file is not valid JSON" "save the markups again from 3D Slicer")
bad_input(patient-folder-missing EXPECT "-DMATCH_1=patient.yaml: the patient folder has no patient.yaml"
          ARGS preprocess ${in}/no-such-patient)
# A regular file where the stage writes its folder: refused before any work, the file kept.
bad_input(geometry-is-a-file
          EXPECT "-DMATCH_1=geometry-is-a-file/geometry: exists and is not a folder" "-DMATCH_2=move or rename that file"
                 "-DABSENT=${in}/geometry-is-a-file/geometry.*"
          ARGS preprocess ${in}/geometry-is-a-file)

# --- case files and meshes -----------------------------------------------------------------
set(cases ${in}/cases)
bad_input(case-empty EXPECT "-DMATCH_1=empty.yaml: the case file has neither a solid nor a fluid section"
          "-DABSENT=${cases}/out-empty" ARGS case ${cases}/empty.yaml --output ${cases}/out-empty)
bad_input(case-syntax EXPECT "-DMATCH_1=syntax.yaml:8: YAML syntax error" "-DABSENT=${cases}/out-syntax"
          ARGS case ${cases}/syntax.yaml --output ${cases}/out-syntax)
bad_input(case-missing-required
          EXPECT "-DMATCH_1=missing-required.yaml:8: field 'solid.materials\\[0\\].youngs_modulus': missing required key"
                 "-DMATCH_2=add 'youngs_modulus: <value in Pa>'" "-DABSENT=${cases}/out-missing"
          ARGS case ${cases}/missing-required.yaml --output ${cases}/out-missing)
bad_input(case-out-of-range
          EXPECT "-DMATCH_1=out-of-range.yaml:8: field 'solid.materials\\[0\\].poisson_ratio' = 0.7: is out of range \\(-1, 0.5\\)"
                 "-DABSENT=${cases}/out-range"
          ARGS case ${cases}/out-of-range.yaml --output ${cases}/out-range)
bad_input(case-negative-thickness
          EXPECT "-DMATCH_1=negative-thickness.yaml:6: field 'solid.mesh.thickness' = -0.1: is out of range > 0 m"
                 "-DABSENT=${cases}/out-thickness"
          ARGS case ${cases}/negative-thickness.yaml --output ${cases}/out-thickness)
bad_input(case-parameter-not-a-number
          EXPECT "-DMATCH_1=bad-parameter.yaml:6: field 'solid.mesh.nx' = sixteen: expects an integer"
                 "-DABSENT=${cases}/out-parameter"
          ARGS case ${cases}/bad-parameter.yaml --output ${cases}/out-parameter)
bad_input(case-set-not-a-number
          EXPECT "-DMATCH_1=shear.yaml:6: field 'solid.mesh.nx' = abc: expects an integer"
                 "-DABSENT=${cases}/out-set"
          ARGS case ${cases}/shear.yaml --set nx=abc --output ${cases}/out-set)
bad_input(case-set-without-value
          EXPECT "-DMATCH_1=field '--set' = nx: expects name=value" "-DABSENT=${cases}/out-set2"
          ARGS case ${cases}/shear.yaml --set nx --output ${cases}/out-set2)
bad_input(mesh-missing
          EXPECT "-DMATCH_1=mesh-missing.yaml:6: field 'solid.mesh.path' = nosuch.msh: the file '.*nosuch.msh' does not exist"
                 "-DMATCH_2=a relative path is taken from the folder of" "-DABSENT=${cases}/out-mesh"
          ARGS case ${cases}/mesh-missing.yaml --output ${cases}/out-mesh)
bad_input(mesh-truncated
          EXPECT "-DMATCH_1=truncated.msh: gmsh cannot read the file" "-DABSENT=${cases}/out-msh"
          ARGS case ${cases}/mesh-truncated.yaml --output ${cases}/out-msh)
bad_input(body-not-watertight
          EXPECT "-DMATCH_1=open-body.yaml:16: .*the surface of solid body 'tetra' is open and has an edge inside the box"
                 "-DMATCH_2=close the surface" "-DABSENT=${cases}/out-open"
          ARGS case ${cases}/open-body.yaml --output ${cases}/out-open)

# A flow that blows up stops at the step its CFL number passes 10, naming the time step and
# the intact checkpoint to continue from.
bad_input(flow-blow-up
          EXPECT "-DMATCH_1=blow-up.yaml:20: field 'fluid.time.time_step' = 2.0: the flow is blowing up: CFL [0-9.]+ at step [0-9]+"
                 "-DMATCH_2=lower time.time_step" "-DMATCH_3=the last checkpoint, .*checkpoint.h5 \\(t = [0-9.]+ s\\), is intact"
          ARGS case ${cases}/blow-up.yaml --set n=16 --set nu=1e-5 --set end_time=200 --output ${cases}/out-blow-up)

# --- output and file system ----------------------------------------------------------------
bad_input(output-under-a-file
          EXPECT "-DMATCH_1=cannot create output folder '.*shear.yaml/out': Not a directory"
          ARGS case ${cases}/shear.yaml --output ${cases}/shear.yaml/out)
# A full disk, simulated by a file-size limit (writes past it fail with EFBIG): the stage
# reports the write that failed, and neither geometry/ nor its staging folder is left.
add_test(NAME robustness.disk-full-preprocess
         COMMAND ${CMAKE_COMMAND} -DEXIT=2 "-DMATCH_1=geometry.tmp-[^/]+-[0-9]+/cleaned.ply: writing the point-cloud file failed"
                 "-DABSENT=${in}/disk-full/geometry*" -P ${expect} --
                 bash -c "ulimit -f 200 && exec \"$0\" --log-level warn preprocess \"$1\""
                 $<TARGET_FILE:valvesim> ${in}/disk-full)
add_test(NAME robustness.disk-full-case
         COMMAND ${CMAKE_COMMAND} -DEXIT=2 "-DMATCH_1=solid_000000.vtu: VTK could not write the file"
                 "-DMATCH_2=the disk is not full" "-DABSENT=${cases}/out-full/solid_000000.vtu" -P ${expect} --
                 bash -c "ulimit -f 4 && exec \"$0\" --log-level warn case \"$1\" --output \"$2\""
                 $<TARGET_FILE:valvesim> ${cases}/shear.yaml ${cases}/out-full)
set_tests_properties(robustness.disk-full-preprocess robustness.disk-full-case
                     PROPERTIES LABELS robustness FIXTURES_REQUIRED bad_inputs TIMEOUT ${short})

# --- command line --------------------------------------------------------------------------
bad_input(cli-print-defaults-with-file EXPECT "-DMATCH_1=FILE excludes --print-defaults"
          ARGS case --print-defaults ${cases}/shear.yaml)
bad_input(cli-synth-print-defaults-with-folder EXPECT "-DMATCH_1=FOLDER excludes --print-defaults"
          "-DABSENT=${in}/synth-unused" ARGS synth ${in}/synth-unused --print-defaults)
bad_input(cli-unknown-option EXPECT "-DMATCH_1=The following argument was not expected: --nosuch"
          ARGS preprocess ${in}/yaml-empty --nosuch)
bad_input(cli-bad-type EXPECT "-DMATCH_1=--type: quad not in \\{tav,bav,bhv\\}"
          "-DABSENT=${in}/synth-unused" ARGS synth ${in}/synth-unused --type quad)

# --- interrupted runs ----------------------------------------------------------------------
add_test(NAME robustness.killed-preprocess
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/killed_run.sh $<TARGET_FILE:valvesim> ${in}/killed)
set_tests_properties(robustness.killed-preprocess PROPERTIES LABELS robustness FIXTURES_REQUIRED bad_inputs
                                                             TIMEOUT ${long})
# `valvesim run` killed with kill -9 during the solve (after its first checkpoint) resumes
# with the same command and reports what the uninterrupted run reports, byte for byte.
add_test(NAME robustness.killed-solve
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/killed_solve.sh $<TARGET_FILE:valvesim>
                 ${PROJECT_SOURCE_DIR}/data/patients/synthetic-tav ${CMAKE_CURRENT_BINARY_DIR}/killed-solve)
set_tests_properties(robustness.killed-solve PROPERTIES LABELS robustness TIMEOUT ${long})

# --- determinism ---------------------------------------------------------------------------
# The same input on the same rank count gives bitwise identical results (determinism.sh
# says what is left out: wall times and the STEP header's date): preprocess and the coupled
# FSI example on 1 rank, and the FSI example on 2 ranks (label mpi).
add_test(NAME robustness.determinism
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/determinism.sh $<TARGET_FILE:valvesim>
                 ${PROJECT_SOURCE_DIR}/data/patients/synthetic-bhv
                 ${PROJECT_SOURCE_DIR}/data/examples/flexible-plate-duct.yaml
                 ${CMAKE_CURRENT_BINARY_DIR}/determinism)
set_tests_properties(robustness.determinism PROPERTIES LABELS robustness TIMEOUT ${long})
add_test(NAME robustness.determinism-2-ranks
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/determinism.sh $<TARGET_FILE:valvesim>
                 ${PROJECT_SOURCE_DIR}/data/patients/synthetic-bhv
                 ${PROJECT_SOURCE_DIR}/data/examples/flexible-plate-duct.yaml
                 ${CMAKE_CURRENT_BINARY_DIR}/determinism-2-ranks ${VALVESIM_MPIEXEC} 2)
set_tests_properties(robustness.determinism-2-ranks PROPERTIES LABELS "robustness;mpi" TIMEOUT ${long}
  ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1;OMPI_MCA_rmaps_base_oversubscribe=1")

# --- privacy -------------------------------------------------------------------------------
# Identifying metadata of the input (PLY comments and obj_info naming a patient, a birth date
# and a hospital) reaches neither the log nor any output file; the patient ID of
# patient.yaml does (privacy.cmake).
add_test(NAME robustness.privacy
         COMMAND ${CMAKE_COMMAND} -DVALVESIM=$<TARGET_FILE:valvesim> -DPATIENT=${in}/privacy
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/privacy.cmake)
set_tests_properties(robustness.privacy PROPERTIES LABELS robustness FIXTURES_REQUIRED bad_inputs
                                                    TIMEOUT ${long})

# --- checkpoints ---------------------------------------------------------------------------
# A damaged checkpoint is detected by its checksums and the previous one used; the restarted
# run equals the uninterrupted one bitwise (checkpoint_fallback.cmake).
add_test(NAME robustness.checkpoint-fallback
         COMMAND ${CMAKE_COMMAND} -DVALVESIM=$<TARGET_FILE:valvesim>
                 -DCASE=${PROJECT_SOURCE_DIR}/data/examples/flexible-plate-duct.yaml
                 -DWORK=${CMAKE_CURRENT_BINARY_DIR}/checkpoint-fallback
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/checkpoint_fallback.cmake)
set_tests_properties(robustness.checkpoint-fallback PROPERTIES LABELS robustness TIMEOUT ${long})
