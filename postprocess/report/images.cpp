#include "postprocess/report/images.hpp"

#include <fmt/format.h>
#include <vtkActor.h>
#include <vtkCamera.h>
#include <vtkCellData.h>
#include <vtkColorTransferFunction.h>
#include <vtkDataSetMapper.h>
#include <vtkDataSetSurfaceFilter.h>
#include <vtkImageData.h>
#include <vtkPNGWriter.h>
#include <vtkPointData.h>
#include <vtkProperty.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkWarpVector.h>
#include <vtkWindowToImageFilter.h>
#include <vtkXMLUnstructuredGridReader.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "common/core/error.hpp"
#include "common/io/atomic_file.hpp"

namespace valvesim::postprocess {

namespace {

template <class T>
using Ptr = vtkSmartPointer<T>;

struct Stop {
  double at;  // position in [0, 1]
  double r, g, b;
};

// Piecewise-linear colour map between the stops (at ascending), clamped at the ends.
std::array<unsigned char, 3> lerp(const Stop* stops, int n, double s) {
  s = std::clamp(s, 0.0, 1.0);
  int k = 0;
  while (k + 2 < n && s > stops[k + 1].at) ++k;
  const Stop& a = stops[k];
  const Stop& b = stops[k + 1];
  const double w = (s - a.at) / (b.at - a.at);
  auto c = [&](double x, double y) {
    return static_cast<unsigned char>(std::lround(std::clamp(x + w * (y - x), 0.0, 255.0)));
  };
  return {c(a.r, b.r), c(a.g, b.g), c(a.b, b.b)};
}

// Diverging blue - white - red (the end colours of Moreland's cool-warm map).
constexpr Stop kSigned[] = {{0.0, 59, 76, 192}, {0.5, 245, 245, 245}, {1.0, 180, 4, 38}};
// Sequential light yellow - orange - dark red for stresses.
constexpr Stop kStress[] = {{0.0, 255, 255, 229}, {0.5, 253, 141, 60}, {1.0, 128, 0, 38}};

}  // namespace

std::array<unsigned char, 3> signed_field_colour(double value, double limit) {
  return lerp(kSigned, 3, 0.5 + 0.5 * value / limit);
}

std::array<unsigned char, 3> stress_colour(double value, double vm_max) {
  return lerp(kStress, 3, value / vm_max);
}

std::string png_of_signed_field(const ScalarImage& image, double limit, int zoom) {
  if (image.width <= 0 || image.height <= 0 ||
      image.values.size() != static_cast<std::size_t>(image.width) * image.height) {
    throw std::invalid_argument(fmt::format("png_of_signed_field: a {} x {} image with {} values",
                                            image.width, image.height, image.values.size()));
  }
  if (zoom < 1 || !(limit > 0)) {
    throw std::invalid_argument(
        fmt::format("png_of_signed_field: zoom {} and limit {} (need >= 1 and > 0)", zoom, limit));
  }
  const int w = image.width * zoom, h = image.height * zoom;
  auto data = Ptr<vtkImageData>::New();
  data->SetDimensions(w, h, 1);
  data->AllocateScalars(VTK_UNSIGNED_CHAR, 3);
  auto* px = static_cast<unsigned char*>(data->GetScalarPointer());
  for (int y = 0; y < h; ++y) {
    // VTK's rows run from the bottom; the image's from the top.
    const int row = image.height - 1 - y / zoom;
    for (int x = 0; x < w; ++x) {
      const double v = image.values[static_cast<std::size_t>(row) * image.width + x / zoom];
      const std::array<unsigned char, 3> c = std::isfinite(v)
                                                 ? signed_field_colour(v, limit)
                                                 : std::array<unsigned char, 3>{150, 150, 150};
      unsigned char* p = px + 3 * (static_cast<std::size_t>(y) * w + x);
      p[0] = c[0];
      p[1] = c[1];
      p[2] = c[2];
    }
  }
  auto writer = Ptr<vtkPNGWriter>::New();
  writer->SetWriteToMemory(1);
  writer->SetInputData(data);
  writer->Write();
  vtkUnsignedCharArray* out = writer->GetResult();
  if (out == nullptr || out->GetNumberOfValues() == 0) {
    throw std::runtime_error("png_of_signed_field: VTK's PNG writer gave no bytes");
  }
  return std::string(reinterpret_cast<const char*>(out->GetPointer(0)),
                     static_cast<std::size_t>(out->GetNumberOfValues()));
}

std::string base64(const std::string& bytes) {
  static const char* table = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const auto n = (static_cast<unsigned char>(bytes[i]) << 16) |
                   (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                   static_cast<unsigned char>(bytes[i + 2]);
    out += table[(n >> 18) & 63];
    out += table[(n >> 12) & 63];
    out += table[(n >> 6) & 63];
    out += table[n & 63];
  }
  if (i < bytes.size()) {
    const bool two = i + 1 < bytes.size();
    const auto n = (static_cast<unsigned char>(bytes[i]) << 16) |
                   (two ? static_cast<unsigned char>(bytes[i + 1]) << 8 : 0);
    out += table[(n >> 18) & 63];
    out += table[(n >> 12) & 63];
    out += two ? table[(n >> 6) & 63] : '=';
    out += '=';
  }
  return out;
}

void render_leaflets_png(const std::filesystem::path& vtu, const std::filesystem::path& png,
                         double vm_max, int size) {
  if (!std::filesystem::exists(vtu)) {
    throw Error("does not exist", file_context(vtu), "run `valvesim solve PATIENT_DIR` first");
  }
  auto reader = Ptr<vtkXMLUnstructuredGridReader>::New();
  reader->SetFileName(vtu.c_str());
  reader->Update();
  vtkUnstructuredGrid* grid = reader->GetOutput();
  if (grid == nullptr || grid->GetNumberOfCells() == 0 ||
      grid->GetPointData()->GetArray("displacement") == nullptr ||
      grid->GetCellData()->GetArray("von_mises") == nullptr) {
    throw Error(
        "is not a leaflet result (no cells, point data displacement or cell data "
        "von_mises)",
        file_context(vtu), "rerun `valvesim solve PATIENT_DIR`");
  }
  grid->GetPointData()->SetActiveVectors("displacement");
  auto warp = Ptr<vtkWarpVector>::New();
  warp->SetInputData(grid);
  warp->SetScaleFactor(1.0);
  auto surface = Ptr<vtkDataSetSurfaceFilter>::New();
  surface->SetInputConnection(warp->GetOutputPort());
  surface->Update();

  auto colours = Ptr<vtkColorTransferFunction>::New();
  for (const Stop& s : kStress)
    colours->AddRGBPoint(s.at * vm_max, s.r / 255, s.g / 255, s.b / 255);
  colours->ClampingOn();
  auto mapper = Ptr<vtkDataSetMapper>::New();
  mapper->SetInputConnection(surface->GetOutputPort());
  mapper->SetScalarModeToUseCellFieldData();
  mapper->SelectColorArray("von_mises");
  mapper->SetLookupTable(colours);
  mapper->UseLookupTableScalarRangeOn();
  mapper->ScalarVisibilityOn();
  auto actor = Ptr<vtkActor>::New();
  actor->SetMapper(mapper);
  // Mostly ambient light, so that the colours stay those of the legend.
  actor->GetProperty()->SetAmbient(0.6);
  actor->GetProperty()->SetDiffuse(0.45);
  actor->GetProperty()->SetSpecular(0.0);

  auto renderer = Ptr<vtkRenderer>::New();
  renderer->AddActor(actor);
  renderer->SetBackground(1, 1, 1);
  // From the aorta (+z of the valve frame) down the axis, x to the right.
  double b[6];
  surface->GetOutput()->GetBounds(b);
  const double cx = 0.5 * (b[0] + b[1]), cy = 0.5 * (b[2] + b[3]), cz = 0.5 * (b[4] + b[5]);
  vtkCamera* camera = renderer->GetActiveCamera();
  camera->SetFocalPoint(cx, cy, cz);
  camera->SetPosition(cx, cy, cz + 10 * std::max(b[1] - b[0], b[3] - b[2]));
  camera->SetViewUp(0, 1, 0);
  camera->ParallelProjectionOn();
  renderer->ResetCamera();

  auto window = Ptr<vtkRenderWindow>::New();
  window->SetOffScreenRendering(1);
  window->AddRenderer(renderer);
  window->SetSize(size, size);
  window->Render();
  auto grab = Ptr<vtkWindowToImageFilter>::New();
  grab->SetInput(window);
  grab->ReadFrontBufferOff();
  grab->Update();
  auto writer = Ptr<vtkPNGWriter>::New();
  writer->SetWriteToMemory(1);
  writer->SetInputConnection(grab->GetOutputPort());
  writer->Write();
  vtkUnsignedCharArray* out = writer->GetResult();
  if (out == nullptr || out->GetNumberOfValues() == 0) {
    throw Error("VTK rendered no image", file_context(png),
                "run under an X display (xvfb-run -a valvesim ...)");
  }
  io::write_text_atomic(png, std::string(reinterpret_cast<const char*>(out->GetPointer(0)),
                                         static_cast<std::size_t>(out->GetNumberOfValues())));
}

}  // namespace valvesim::postprocess
