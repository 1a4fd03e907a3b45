#pragma once
// Images of the valve report (docs/report.md, "Images"): planes of the axial velocity
// coloured on a diverging scale (written as PNG without a display), and the deformed leaflets
// coloured by von Mises stress, rendered off-screen with VTK (that needs an X display: the
// report runs it as `valvesim render-leaflets` in a child process, under xvfb-run when there
// is no display). VTK stays inside images.cpp.
#include <array>
#include <filesystem>
#include <string>
#include <vector>

namespace valvesim::postprocess {

/// A scalar sampled on a regular grid of pixels, row 0 at the top; NaN where there is no
/// fluid (bodies, outside the lumen).
struct ScalarImage {
  int width = 0;
  int height = 0;
  std::vector<double> values;  ///< width * height, row by row from the top
};

/// PNG bytes of `image` scaled up `zoom` times (nearest pixel), coloured blue - white - red
/// over [-limit, limit], grey where NaN. Throws std::invalid_argument for an empty image, a
/// size that does not match, zoom < 1 or limit <= 0.
std::string png_of_signed_field(const ScalarImage& image, double limit, int zoom);

/// The colours png_of_signed_field gives `value` (r, g, b in 0..255), for legends.
std::array<unsigned char, 3> signed_field_colour(double value, double limit);

/// Standard base64 of `bytes` (for data: URIs in the self-contained HTML).
std::string base64(const std::string& bytes);

/// Renders the solid result `vtu` (point data "displacement", cell data "von_mises" [Pa])
/// deformed, seen from the aorta along -z of the valve frame, coloured by von Mises stress
/// over [0, vm_max] (white to dark red), into the PNG `png` (size x size pixels). Needs an X
/// display (Debian's VTK); throws Error for a missing array or an unreadable file.
void render_leaflets_png(const std::filesystem::path& vtu, const std::filesystem::path& png,
                         double vm_max, int size);

/// The colours render_leaflets_png gives a von Mises stress (r, g, b in 0..255).
std::array<unsigned char, 3> stress_colour(double value, double vm_max);

}  // namespace valvesim::postprocess
