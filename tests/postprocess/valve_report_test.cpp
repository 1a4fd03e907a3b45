// The report stage's free-edge ordering (postprocess/report/valve_report.hpp) on a plate
// whose free edge is known: its y = Ly side from one corner (a commissure) to the other.
#include <gtest/gtest.h>

#include <array>
#include <limits>
#include <set>
#include <stdexcept>

#include "common/mesh/generators.hpp"
#include "postprocess/metrics/orifice.hpp"
#include "postprocess/report/images.hpp"
#include "postprocess/report/valve_report.hpp"

using namespace valvesim;

namespace {

// A 6 x 3 plate of 0.4 mm thickness as leaflet "A": free edge y = 3 mm, commissures its
// two corners, in both node layers.
mesh::VolumeMesh leaflet_plate() {
  mesh::PlateSpec spec;
  spec.Lx = 6e-3;
  spec.Ly = 3e-3;
  spec.thickness = 4e-4;
  spec.nx = 6;
  spec.ny = 3;
  mesh::VolumeMesh m = mesh::make_plate(spec);
  m.cell_sets["leaflet-A"] = m.cell_sets.at("all");
  m.node_sets["free-edge-A"] = m.node_sets.at("ymax");
  std::vector<std::int32_t> tips;
  for (std::int32_t n : m.node_sets.at("ymax")) {
    const double x = m.points(0, n);
    if (x < 1e-9 || x > 6e-3 - 1e-9) tips.push_back(n);
  }
  m.node_sets["commissures-A"] = tips;
  return m;
}

}  // namespace

TEST(ValveReport, FreeEdgeRunsFromCommissureToCommissureThroughTheThickness) {
  const mesh::VolumeMesh m = leaflet_plate();
  const auto chain = postprocess::ordered_free_edge(m, "A");
  ASSERT_EQ(chain.size(), 7u);  // nx + 1 points
  const double x0 = m.points(0, chain.front()[0]);
  for (std::size_t i = 0; i < chain.size(); ++i) {
    const Eigen::Vector3d bottom = m.points.col(chain[i][0]), top = m.points.col(chain[i][1]);
    EXPECT_NEAR(bottom.y(), 3e-3, 1e-12);
    // The pair is one point of the mid-surface: same x, y; 0.4 mm apart through the thickness.
    EXPECT_NEAR((top - bottom).head<2>().norm(), 0.0, 1e-12);
    EXPECT_NEAR(std::abs(top.z() - bottom.z()), 4e-4, 1e-12);
    // Monotonic from one corner to the other, 1 mm apart.
    EXPECT_NEAR(std::abs(bottom.x() - x0), 1e-3 * static_cast<double>(i), 1e-12);
  }
}

TEST(ValveReport, FreeEdgeErrorsNameTheLeaflet) {
  mesh::VolumeMesh m = leaflet_plate();
  EXPECT_THROW(postprocess::ordered_free_edge(m, "B"), std::invalid_argument);
  // A free-edge set with a gap (its middle node removed, both layers) is not one chain.
  const auto chain = postprocess::ordered_free_edge(m, "A");
  auto& set = m.node_sets["free-edge-A"];
  std::set<std::int32_t> drop = {chain[3][0], chain[3][1]};
  set.erase(std::remove_if(set.begin(), set.end(), [&](std::int32_t n) { return drop.count(n); }),
            set.end());
  try {
    postprocess::ordered_free_edge(m, "A");
    ADD_FAILURE() << "no error";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("leaflet A"), std::string::npos) << e.what();
  }
}

// The report's images (postprocess/report/images.hpp).
TEST(ReportImages, Base64MatchesTheTestVectorsOfRfc4648) {
  // RFC 4648, section 10.
  EXPECT_EQ(postprocess::base64(""), "");
  EXPECT_EQ(postprocess::base64("f"), "Zg==");
  EXPECT_EQ(postprocess::base64("fo"), "Zm8=");
  EXPECT_EQ(postprocess::base64("foo"), "Zm9v");
  EXPECT_EQ(postprocess::base64("foob"), "Zm9vYg==");
  EXPECT_EQ(postprocess::base64("fooba"), "Zm9vYmE=");
  EXPECT_EQ(postprocess::base64("foobar"), "Zm9vYmFy");
}

TEST(ReportImages, SignedFieldIsAPngOfTheZoomedSizeWithTheScaleColours) {
  postprocess::ScalarImage im;
  im.width = 3;
  im.height = 2;
  im.values = {-2.0, 0.0, 1.0, std::numeric_limits<double>::quiet_NaN(), 0.5, -0.5};
  const std::string png = postprocess::png_of_signed_field(im, 1.0, 4);
  // The PNG signature, then the IHDR chunk: width and height big-endian (PNG spec 11.2.2).
  ASSERT_GT(png.size(), 24u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  EXPECT_EQ(png.substr(12, 4), "IHDR");
  auto be32 = [&](std::size_t at) {
    return (static_cast<unsigned char>(png[at]) << 24) |
           (static_cast<unsigned char>(png[at + 1]) << 16) |
           (static_cast<unsigned char>(png[at + 2]) << 8) | static_cast<unsigned char>(png[at + 3]);
  };
  EXPECT_EQ(be32(16), 12u);
  EXPECT_EQ(be32(20), 8u);
  // The scale: blue at -limit (and beyond), near-white at 0, red at +limit.
  using C = std::array<unsigned char, 3>;
  EXPECT_EQ(postprocess::signed_field_colour(-1, 1), (C{59, 76, 192}));
  EXPECT_EQ(postprocess::signed_field_colour(-3, 1), (C{59, 76, 192}));
  EXPECT_EQ(postprocess::signed_field_colour(0, 1), (C{245, 245, 245}));
  EXPECT_EQ(postprocess::signed_field_colour(2, 2), (C{180, 4, 38}));
  EXPECT_EQ(postprocess::stress_colour(0, 5), (C{255, 255, 229}));
  EXPECT_EQ(postprocess::stress_colour(5, 5), (C{128, 0, 38}));
  EXPECT_THROW(postprocess::png_of_signed_field(im, 0.0, 1), std::invalid_argument);
  im.values.pop_back();
  EXPECT_THROW(postprocess::png_of_signed_field(im, 1.0, 1), std::invalid_argument);
}
