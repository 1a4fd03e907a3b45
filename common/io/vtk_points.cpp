#include "common/io/vtk_points.hpp"

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkDataObject.h>
#include <vtkGenericDataObjectReader.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPointSet.h>
#include <vtkPoints.h>
#include <vtkSmartPointer.h>
#include <vtkXMLGenericDataObjectReader.h>

#include <algorithm>
#include <cctype>
#include <string>

#include "common/core/error.hpp"
#include "common/io/vtk_error_capture.hpp"

namespace valvesim::io {
namespace {

VtkPointsFile from_point_set(vtkPointSet* set, const std::filesystem::path& path) {
  VtkPointsFile out;
  const vtkIdType n = set->GetNumberOfPoints();
  out.points.resize(3, static_cast<Eigen::Index>(n));
  for (vtkIdType i = 0; i < n; ++i) {
    double x[3];
    set->GetPoint(i, x);
    out.points.col(static_cast<Eigen::Index>(i)) = Eigen::Vector3d(x[0], x[1], x[2]);
  }
  if (vtkDataArray* label = set->GetPointData()->GetArray("label")) {
    if (label->GetNumberOfComponents() != 1 || label->GetNumberOfTuples() != n) {
      throw Error("the point array 'label' has " + std::to_string(label->GetNumberOfComponents()) +
                      " components and " + std::to_string(label->GetNumberOfTuples()) +
                      " values for " + std::to_string(n) + " points",
                  file_context(path, "label"), "give one integer label per point");
    }
    out.label.resize(static_cast<std::size_t>(n));
    for (vtkIdType i = 0; i < n; ++i) out.label[static_cast<std::size_t>(i)] = label->GetTuple1(i);
  }
  auto copy_arrays = [](vtkFieldData* data, std::map<std::string, Eigen::MatrixXd>& into) {
    for (int a = 0; a < data->GetNumberOfArrays(); ++a) {
      vtkDataArray* array = vtkDataArray::SafeDownCast(data->GetAbstractArray(a));
      if (array == nullptr || array->GetName() == nullptr) continue;
      const int nc = array->GetNumberOfComponents();
      const vtkIdType nt = array->GetNumberOfTuples();
      Eigen::MatrixXd m(nc, static_cast<Eigen::Index>(nt));
      for (vtkIdType t = 0; t < nt; ++t) {
        for (int c = 0; c < nc; ++c) m(c, static_cast<Eigen::Index>(t)) = array->GetComponent(t, c);
      }
      into[array->GetName()] = std::move(m);
    }
  };
  copy_arrays(set->GetPointData(), out.point_data);
  copy_arrays(set->GetCellData(), out.cell_data);
  return out;
}

}  // namespace

VtkPointsFile read_vtk_points(const std::filesystem::path& path) {
  if (!std::filesystem::exists(path)) {
    throw Error("the file does not exist", file_context(path), "check the path");
  }
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  detail::VtkErrorCapture capture;
  vtkSmartPointer<vtkDataObject> data;
  if (ext == ".vtk") {
    vtkNew<vtkGenericDataObjectReader> reader;
    capture.watch_algorithm(reader);
    reader->SetFileName(path.c_str());
    reader->Update();
    if (capture.has_errors() || reader->GetOutput() == nullptr) {
      throw Error("cannot read the legacy VTK file (" + capture.text() + ")", file_context(path),
                  "export the points again as .vtk, .vtp or .ply");
    }
    data = reader->GetOutput();
  } else {
    vtkNew<vtkXMLGenericDataObjectReader> reader;
    capture.watch_xml_reader(reader);
    reader->SetFileName(path.c_str());
    reader->Update();
    if (capture.has_errors() || reader->GetOutput() == nullptr) {
      throw Error("cannot read the file as VTK XML (" + capture.text() + ")", file_context(path),
                  "give a .vtp or .vtu file written by VTK or ParaView (or a .ply / .csv "
                  "cloud); a damaged file: export it again");
    }
    data = reader->GetOutput();
  }
  auto* set = vtkPointSet::SafeDownCast(data);
  if (set == nullptr) {
    throw Error(
        std::string("the file holds a ") + data->GetClassName() + ", not a dataset of points",
        file_context(path), "save the points as poly data (.vtp) or an unstructured grid");
  }
  return from_point_set(set, path);
}

}  // namespace valvesim::io
