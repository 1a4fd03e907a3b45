#include "common/io/vtu_writer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>
#include <string>

#include "common/core/error.hpp"
#include "tests/common/io/temp_folder.hpp"

namespace valvesim::io {
namespace {

using VtuWriterTest = testing::TempFolderTest;

// Two unit hexahedra side by side along x: 3 x 2 x 2 = 12 points.
UnstructuredGrid two_hexes() {
  UnstructuredGrid g;
  g.points.resize(3, 12);
  int n = 0;
  for (int k = 0; k < 2; ++k) {
    for (int j = 0; j < 2; ++j) {
      for (int i = 0; i < 3; ++i) g.points.col(n++) << 0.1 * i, 0.25 * j + 1e-17, -0.3 * k;
    }
  }
  auto id = [](int i, int j, int k) { return static_cast<std::int64_t>(i + 3 * j + 6 * k); };
  for (int c = 0; c < 2; ++c) {
    g.add_cell(vtk_cell::kHexahedron, {id(c, 0, 0), id(c + 1, 0, 0), id(c + 1, 1, 0), id(c, 1, 0),
                                       id(c, 0, 1), id(c + 1, 0, 1), id(c + 1, 1, 1), id(c, 1, 1)});
  }
  std::vector<double> displacement(36);
  std::vector<double> pressure(12);
  for (int p = 0; p < 12; ++p) {
    for (int d = 0; d < 3; ++d) displacement[3 * p + d] = std::sin(1.0 + p + 0.3 * d) / 7.0;
    pressure[p] = 1.0 / (p + 3.0);
  }
  g.add_point_data("displacement", 3, displacement);
  g.add_point_data("pressure", 1, pressure);
  g.add_cell_data("material_id", 1, {1.0, 2.0});
  g.add_cell_data("stress", 6, {1, 2, 3, 4, 5, 6, -1, -2, -3, -4, -5, -6.125});
  g.time = 0.1 + 0.2;  // 0.30000000000000004: needs all 17 digits
  return g;
}

void expect_same_arrays(const std::vector<DataArray>& a, const std::vector<DataArray>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].name, b[i].name);
    EXPECT_EQ(a[i].components, b[i].components) << a[i].name;
    EXPECT_EQ(a[i].values, b[i].values) << a[i].name;  // exact: stored as Float64
  }
}

TEST_F(VtuWriterTest, TwoHexRoundTripIsExact) {
  const UnstructuredGrid g = two_hexes();
  const auto path = dir() / "out" / "hex.vtu";
  write_vtu(path, g);
  EXPECT_EQ(listing(dir() / "out"), std::vector<std::string>{"hex.vtu"});  // no temp left

  const UnstructuredGrid r = read_vtu(path);
  EXPECT_EQ(r.points, g.points);
  EXPECT_EQ(r.connectivity, g.connectivity);
  EXPECT_EQ(r.offsets, (std::vector<std::int64_t>{8, 16}));
  EXPECT_EQ(r.cell_types, (std::vector<std::uint8_t>{12, 12}));
  expect_same_arrays(r.point_data, g.point_data);
  expect_same_arrays(r.cell_data, g.cell_data);
  EXPECT_EQ(r.time, g.time);
}

TEST_F(VtuWriterTest, FileIsAppendedZlibCompressedWithTimeValue) {
  const auto path = dir() / "hex.vtu";
  write_vtu(path, two_hexes());
  const std::string text = slurp(path);
  EXPECT_NE(text.find("compressor=\"vtkZLibDataCompressor\""), std::string::npos);
  EXPECT_NE(text.find("header_type=\"UInt64\""), std::string::npos);
  EXPECT_NE(text.find("<AppendedData encoding=\"raw\">"), std::string::npos);
  EXPECT_NE(text.find("Name=\"TimeValue\""), std::string::npos);
}

TEST_F(VtuWriterTest, NoTimeMeansNoTimeValue) {
  UnstructuredGrid g = two_hexes();
  g.time = std::nan("");
  const auto path = dir() / "notime.vtu";
  write_vtu(path, g);
  EXPECT_EQ(slurp(path).find("TimeValue"), std::string::npos);
  EXPECT_TRUE(std::isnan(read_vtu(path).time));
}

TEST_F(VtuWriterTest, MixedCellTypesRoundTrip) {
  UnstructuredGrid g;
  g.points.resize(3, 4);
  g.points << 0, 1, 0, 0,  //
      0, 0, 1, 0,          //
      0, 0, 0, 1;
  g.add_cell(vtk_cell::kVertex, {3});
  g.add_cell(vtk_cell::kLine, {0, 3});
  g.add_cell(vtk_cell::kTriangle, {0, 1, 2});
  g.add_cell(vtk_cell::kQuad, {0, 1, 3, 2});
  const auto path = dir() / "mixed.vtu";
  write_vtu(path, g);
  const UnstructuredGrid r = read_vtu(path);
  EXPECT_EQ(r.cell_types, g.cell_types);
  EXPECT_EQ(r.offsets, (std::vector<std::int64_t>{1, 3, 6, 10}));
  EXPECT_EQ(r.connectivity, g.connectivity);
  EXPECT_TRUE(r.point_data.empty());
}

TEST_F(VtuWriterTest, AddDataChecksSizes) {
  UnstructuredGrid g = two_hexes();
  EXPECT_THROW(g.add_point_data("velocity", 3, std::vector<double>(35)), std::invalid_argument);
  EXPECT_THROW(g.add_cell_data("area", 1, {1.0}), std::invalid_argument);
  EXPECT_THROW(g.add_point_data("pressure", 1, std::vector<double>(12)), std::invalid_argument);
  EXPECT_THROW(g.add_point_data("zero", 0, {}), std::invalid_argument);
  EXPECT_EQ(g.point_data.size(), 2u);
  EXPECT_EQ(g.cell_data.size(), 2u);
}

// Expects write_vtu to throw an Error mentioning `needle` and the path, and to leave
// no file behind.
void expect_rejected(const std::filesystem::path& path, const UnstructuredGrid& g,
                     const std::string& needle) {
  try {
    write_vtu(path, g);
    ADD_FAILURE() << "expected valvesim::Error mentioning " << needle;
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path.string()), std::string::npos) << what;
    EXPECT_NE(what.find(needle), std::string::npos) << what;
  }
  EXPECT_FALSE(std::filesystem::exists(path));
}

TEST_F(VtuWriterTest, InvalidGridsAreRejectedWithoutWriting) {
  const auto path = dir() / "bad.vtu";
  {
    UnstructuredGrid g = two_hexes();
    g.connectivity[13] = 12;  // one past the last point
    expect_rejected(path, g, "refers to point 12, but the grid has 12 points");
  }
  {
    UnstructuredGrid g = two_hexes();
    g.connectivity[0] = -1;
    expect_rejected(path, g, "refers to point -1");
  }
  {
    UnstructuredGrid g = two_hexes();
    g.point_data[0].values.pop_back();  // bypasses add_point_data's check
    expect_rejected(path, g, "point_data.displacement");
  }
  {
    UnstructuredGrid g = two_hexes();
    g.offsets = {8, 15};  // second hex with 7 points
    expect_rejected(path, g, "needs 8 points, but lists 7");
  }
  {
    UnstructuredGrid g = two_hexes();
    g.offsets.pop_back();
    expect_rejected(path, g, "2 cell types but 1 offsets");
  }
  {
    UnstructuredGrid g = two_hexes();
    g.points(1, 4) = std::nan("");
    expect_rejected(path, g, "point 4 has a non-finite coordinate");
  }
  EXPECT_TRUE(listing().empty());
}

TEST_F(VtuWriterTest, UnwritableLocationIsAnErrorNamingThePath) {
  const auto path = blocker() / "fields" / "hex.vtu";
  try {
    write_vtu(path, two_hexes());
    FAIL() << "expected valvesim::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
}

void expect_read_error(const std::filesystem::path& path) {
  try {
    read_vtu(path);
    ADD_FAILURE() << "expected valvesim::Error reading " << path;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    EXPECT_FALSE(e.fix().empty());
  }
}

TEST_F(VtuWriterTest, MissingFileIsAnErrorNamingTheFile) {
  expect_read_error(dir() / "does_not_exist.vtu");
}

TEST_F(VtuWriterTest, GarbageFileIsAnErrorNamingTheFile) {
  const auto path = dir() / "garbage.vtu";
  spit(path, "this is not XML at all\n\x01\x02\x03");
  expect_read_error(path);
}

TEST_F(VtuWriterTest, TruncatedFileIsAnErrorNamingTheFile) {
  const auto good = dir() / "good.vtu";
  write_vtu(good, two_hexes());
  const std::string text = slurp(good);
  const auto path = dir() / "truncated.vtu";
  spit(path, text.substr(0, text.size() - 200));  // cut into the appended data
  expect_read_error(path);
  spit(path, text.substr(0, text.size() / 4));  // cut into the XML header
  expect_read_error(path);
}

}  // namespace
}  // namespace valvesim::io
