#!/usr/bin/env bash
# Writes the bad inputs of the robustness tests (tests/robustness/CMakeLists.txt) into OUT:
# one patient folder or case file per test, each derived from a valid one by one defect.
#
#   bash make_inputs.sh OUT SOURCE_ROOT
set -euo pipefail
out=$1
src=$2
base=$src/data/patients/synthetic-tav
ply=$base/pointcloud/points.ply
rm -rf "$out"
mkdir -p "$out"
cd "$out"
export LC_ALL=C
# N bytes of reproducible binary garbage
garbage() { awk -v n="$1" 'BEGIN { srand(7); for (i = 0; i < n; i++) printf "%c", int(rand() * 256) }'; }

# A patient folder NAME: the bundled TAV's patient.yaml and cloud (replaced by the caller).
patient() {
  mkdir -p "$1/pointcloud"
  cp "$base/patient.yaml" "$1/"
  cp "$ply" "$1/pointcloud/"
}
# A patient whose cloud is FILE (relative to the folder) with the TAV's labels.
patient_with_cloud() {
  mkdir -p "$1/pointcloud"
  sed "s#pointcloud/points.ply#$2#" "$base/patient.yaml" > "$1/patient.yaml"
}
header_lines=$(grep -n '^end_header' "$ply" | cut -d: -f1)
# The TAV's cloud as CSV x,y,z,label.
csv_of_ply() { tail -n +"$((header_lines + 1))" "$ply" | awk '{print $1 "," $2 "," $3 "," $4}'; }

# --- point clouds -------------------------------------------------------------------------
patient ply-empty; : > ply-empty/pointcloud/points.ply
patient ply-truncated; head -c 300000 "$ply" > ply-truncated/pointcloud/points.ply
patient ply-garbage; garbage 65536 > ply-garbage/pointcloud/points.ply
# binary garbage behind a valid-looking header
patient ply-binary-body
{ sed -n "1,${header_lines}p" "$ply" | sed 's/format ascii 1.0/format binary_little_endian 1.0/'
  garbage 1000; } > ply-binary-body/pointcloud/points.ply
patient ply-nan; awk -v h="$header_lines" 'NR == h + 20 {$1 = "nan"} {print}' "$ply" > ply-nan/pointcloud/points.ply
patient ply-inf; awk -v h="$header_lines" 'NR == h + 20 {$2 = "inf"} {print}' "$ply" > ply-inf/pointcloud/points.ply
patient ply-no-label
{ sed -n "1,${header_lines}p" "$ply" | grep -v 'property int label'
  tail -n +"$((header_lines + 1))" "$ply" | awk '{print $1, $2, $3}'; } > ply-no-label/pointcloud/points.ply

patient_with_cloud csv-nan pointcloud/points.csv
{ echo "x,y,z,label"; csv_of_ply | awk -F, 'NR == 50 {$3 = "nan"} {print $1 "," $2 "," $3 "," $4}'; } > csv-nan/pointcloud/points.csv
patient_with_cloud csv-inf pointcloud/points.csv
{ echo "x,y,z,label"; csv_of_ply | awk -F, 'NR == 50 {$1 = "-inf"} {print $1 "," $2 "," $3 "," $4}'; } > csv-inf/pointcloud/points.csv
patient_with_cloud csv-malformed pointcloud/points.csv
{ echo "x,y,z,label"; csv_of_ply | awk -F, 'NR == 120 {$2 = "12.3abc"} {print $1 "," $2 "," $3 "," $4}'; } > csv-malformed/pointcloud/points.csv
patient_with_cloud csv-short-line pointcloud/points.csv
{ echo "x,y,z,label"; csv_of_ply | awk -F, 'NR == 77 {print $1 "," $2; next} {print}'; } > csv-short-line/pointcloud/points.csv
patient_with_cloud csv-fractional-label pointcloud/points.csv
{ echo "x,y,z,label"; csv_of_ply | awk -F, 'NR == 9 {$4 = "1.5"} {print $1 "," $2 "," $3 "," $4}'; } > csv-fractional-label/pointcloud/points.csv
patient_with_cloud csv-too-few-points pointcloud/points.csv
{ echo "x,y,z,label"; csv_of_ply | awk 'NR <= 40'; } > csv-too-few-points/pointcloud/points.csv
patient_with_cloud csv-no-z-column pointcloud/points.csv
{ echo "x,y,label"; csv_of_ply | awk -F, '{print $1 "," $2 "," $4}'; } > csv-no-z-column/pointcloud/points.csv
patient_with_cloud xyz-two-columns pointcloud/points.xyz
csv_of_ply | awk -F, '{print $1, $2}' > xyz-two-columns/pointcloud/points.xyz
# metres written into a patient declared in mm
patient_with_cloud units-metres-as-mm pointcloud/points.csv
{ echo "x,y,z,label"; csv_of_ply | awk -F, '{printf "%.9g,%.9g,%.9g,%s\n", $1 / 1000, $2 / 1000, $3 / 1000, $4}'; } > units-metres-as-mm/pointcloud/points.csv
patient units-mm-as-metres; sed -i 's/unit: mm/unit: m/' units-mm-as-metres/patient.yaml
# a declared leaflet label that no point carries (leaflet-N's points removed)
patient_with_cloud label-missing pointcloud/points.csv
{ echo "x,y,z,label"; csv_of_ply | awk -F, '$4 != 3'; } > label-missing/pointcloud/points.csv
# a label the patient file does not declare
patient_with_cloud label-undeclared pointcloud/points.csv
{ echo "x,y,z,label"; csv_of_ply | awk -F, 'NR % 100 == 0 {$4 = 7} {print $1 "," $2 "," $3 "," $4}'; } > label-undeclared/pointcloud/points.csv
patient_with_cloud cloud-missing-file pointcloud/nosuch.ply
patient_with_cloud cloud-unknown-extension pointcloud/points.pts
mkdir -p cloud-unknown-extension/pointcloud; cp "$ply" cloud-unknown-extension/pointcloud/points.pts
# binary STL whose header announces 100 triangles but holds 10
patient_with_cloud stl-truncated pointcloud/root.stl
sed -i '/labels:/,/leaflet-N}/d; s#- file: pointcloud/root.stl#- file: pointcloud/root.stl\n    structure: root#' stl-truncated/patient.yaml
{ head -c 80 /dev/zero; printf '\x64\x00\x00\x00'; head -c 500 /dev/zero; } > stl-truncated/pointcloud/root.stl
patient_with_cloud vtp-broken pointcloud/points.vtp
printf '<?xml version="1.0"?>\n<VTKFile type="PolyData" version="1.0">\n<PolyData><Piece NumberOfPoints="1000">\n<Points><DataArray type="Float64" NumberOfComponents="3" format="ascii">1 2 3 4 5\n' > vtp-broken/pointcloud/points.vtp

# --- patient.yaml --------------------------------------------------------------------------
patient yaml-empty; : > yaml-empty/patient.yaml
patient yaml-syntax; sed -i 's/leaflets: \[R, L, N\]/leaflets: [R, L, N/' yaml-syntax/patient.yaml
patient yaml-unknown-key; sed -i 's/  leaflets:/  leaflet:/' yaml-unknown-key/patient.yaml
patient yaml-valve-type; sed -i 's/valve_type: tav/valve_type: quadricuspid/' yaml-valve-type/patient.yaml
patient yaml-leaflet-count; sed -i 's/valve_type: tav/valve_type: bav/' yaml-leaflet-count/patient.yaml
patient yaml-solve-fidelity; printf 'solve:\n  fidelity: ultra\n' >> yaml-solve-fidelity/patient.yaml
patient yaml-solve-flow; printf 'solve:\n  peak_flow: -5 ml/s\n' >> yaml-solve-flow/patient.yaml
patient yaml-negative-thickness; sed -i 's/leaflet_thicknesses: .*/leaflet_thickness: -0.4 mm/' yaml-negative-thickness/patient.yaml
patient yaml-thickness-count; sed -i 's/leaflet_thicknesses: .*/leaflet_thicknesses: [0.4 mm, 0.4 mm]/' yaml-thickness-count/patient.yaml
patient yaml-bare-number; sed -i 's/leaflet_thicknesses: .*/leaflet_element_size: 0.8/' yaml-bare-number/patient.yaml
patient yaml-unknown-unit; sed -i 's/leaflet_thicknesses: .*/inlet_extension: 25 furlongs/' yaml-unknown-unit/patient.yaml
patient yaml-wrong-type; sed -i 's/leaflet_thicknesses: .*/root_element_size: [1 mm, 2 mm]/' yaml-wrong-type/patient.yaml
patient yaml-label-twice; sed -i 's/{value: 3, structure: leaflet-N}/{value: 2, structure: leaflet-N}/' yaml-label-twice/patient.yaml
patient yaml-bad-structure; sed -i 's/structure: leaflet-N}/structure: leaflet-X}/' yaml-bad-structure/patient.yaml
patient yaml-no-id; sed -i '/  id: /d' yaml-no-id/patient.yaml
patient landmarks-missing; echo "landmarks: nosuch.mrk.json" >> landmarks-missing/patient.yaml
patient landmarks-broken; echo "landmarks: landmarks.mrk.json" >> landmarks-broken/patient.yaml
printf '{"markups": [{"type": "Fiducial", "controlPoints": [{"label": "commissure-R-L", "position": [1, 2' > landmarks-broken/landmarks.mrk.json
patient geometry-is-a-file; : > geometry-is-a-file/geometry
# a valid patient, run under a file-size limit (the disk-full test)
patient disk-full
# a valid patient whose cloud carries identifying metadata (PLY comments, obj_info): the
# privacy test checks that none of it reaches the outputs or the log
patient privacy
awk 'NR == 2 {print; print "comment PatientName: Doe^Jane^Q"; print "comment PatientBirthDate: 19500101";
     print "obj_info InstitutionName: St Elsewhere Hospital"; next} {print}' "$ply" > privacy/pointcloud/points.ply
# a valid patient for the killed-run test (killed_run.sh)
patient killed

# --- case files ----------------------------------------------------------------------------
shear=$src/data/verify/solid/sze-cantilever-shear.yaml
mkdir -p cases
: > cases/empty.yaml
sed 's/materials:/materials: [/' "$shear" > cases/syntax.yaml
sed 's/youngs_modulus: 1.2e6, //' "$shear" > cases/missing-required.yaml
sed 's/poisson_ratio: 0.0/poisson_ratio: 0.7/' "$shear" > cases/out-of-range.yaml
sed 's/thickness: 0.1,/thickness: -0.1,/' "$shear" > cases/negative-thickness.yaml
sed 's/nx: ${nx:16}/nx: ${nx:sixteen}/' "$shear" > cases/bad-parameter.yaml
sed 's/mesh: {type: plate, .*}/mesh: {type: file, path: nosuch.msh}/' "$shear" > cases/mesh-missing.yaml
sed 's/mesh: {type: plate, .*}/mesh: {type: file, path: truncated.msh}/' "$shear" > cases/mesh-truncated.yaml
printf '$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 8 1 8\n3 1 0 8\n1\n2\n3\n' > cases/truncated.msh
cp "$shear" cases/shear.yaml
# a lid-driven cavity at a fixed time step far beyond the convective limit: it blows up
sed 's/    cfl: 0.5/    time_step: 2.0/; /initial_time_step/d; s/^  output:/  output:\n    checkpoint_interval: 10/' \
  "$src/data/verify/fluid/lid-driven-cavity.yaml" > cases/blow-up.yaml
# a closed body whose STL has a hole (one triangle of a tetrahedron missing)
cat > cases/open-body.stl <<'STL'
solid open
facet normal 0 0 -1
outer loop
vertex 0.3 0.3 0.3
vertex 0.3 0.7 0.3
vertex 0.7 0.3 0.3
endloop
endfacet
facet normal 0 -1 0
outer loop
vertex 0.3 0.3 0.3
vertex 0.7 0.3 0.3
vertex 0.3 0.3 0.7
endloop
endfacet
facet normal -1 0 0
outer loop
vertex 0.3 0.3 0.3
vertex 0.3 0.3 0.7
vertex 0.3 0.7 0.3
endloop
endfacet
endsolid open
STL
cat > cases/open-body.yaml <<'YAML'
fluid:
  grid:
    x: {range: [0, 1], cells: 8}
    y: {range: [0, 1], cells: 8}
    z: {range: [0, 1], cells: 8}
  boundaries:
    xmin: {type: wall}
    xmax: {type: wall}
    ymin: {type: wall}
    ymax: {type: wall}
    zmin: {type: wall}
    zmax: {type: wall}
  bodies:
    - name: tetra
      kind: solid
      surface: {type: file, path: open-body.stl}
  time: {end_time: 0.1, time_step: 0.1}
YAML
echo "make_inputs.sh: wrote $(find . -maxdepth 1 -mindepth 1 | wc -l) inputs into $out"
