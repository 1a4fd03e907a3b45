#include "common/io/hdf5_file.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <string>

#include "common/core/error.hpp"
#include "tests/common/io/temp_folder.hpp"

namespace valvesim::io {
namespace {

using Hdf5FileTest = testing::TempFolderTest;
using Dims = std::vector<std::uint64_t>;

TEST_F(Hdf5FileTest, DatasetsRoundTripWithShapes) {
  const auto path = dir() / "results" / "solid.h5";
  Eigen::Matrix3Xd points(3, 4);
  points << 0.0, 1.0, 2.0, 3.0,  //
      10.0, 11.0, 12.0, 13.0,    //
      -0.5, 1.0 / 3.0, 1e-300, std::numeric_limits<double>::max();
  Eigen::MatrixXd m(2, 3);
  m << 1, 2, 3, 4, 5, 6;
  const std::vector<double> series = {0.1, 0.2, 0.30000000000000004};
  const std::vector<double> table = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  const std::vector<std::int64_t> conn = {0, 1, 2, std::numeric_limits<std::int64_t>::max()};
  const std::vector<std::int32_t> ids = {-7, 0, 7, 2147483647};
  const double scalar = 9.81;
  {
    Hdf5File f = Hdf5File::create(path);
    f.write("/solid/displacement", points);
    f.write("/solid/deformation_gradient", m);
    f.write("/series", series);
    f.write("/table", table, Dims{2, 3, 2});
    f.write("solid/mesh/connectivity", conn, Dims{2, 2});  // leading '/' optional
    f.write("/solid/mesh/region", ids);
    f.write("/gravity", &scalar, Dims{});
    f.write("/empty", std::vector<double>{});
    f.close();
  }
  Hdf5File f = Hdf5File::open_read(path);
  EXPECT_FALSE(f.is_writable());
  Dims dims;
  // Matrix3Xd: h5py shape (N, 3), row i = point i.
  const std::vector<double> d = f.read("/solid/displacement", &dims);
  EXPECT_EQ(dims, (Dims{4, 3}));
  for (int i = 0; i < 4; ++i) {
    for (int k = 0; k < 3; ++k) EXPECT_EQ(d[3 * i + k], points(k, i));
  }
  EXPECT_EQ(f.read_points("/solid/displacement"), points);
  // General matrix: shape (rows, cols), element (i, j) at [i, j].
  EXPECT_EQ(f.read("/solid/deformation_gradient", &dims), (std::vector<double>{1, 2, 3, 4, 5, 6}));
  EXPECT_EQ(dims, (Dims{2, 3}));
  EXPECT_EQ(f.read("/series", &dims), series);
  EXPECT_EQ(dims, (Dims{3}));
  EXPECT_EQ(f.read("/table", &dims), table);
  EXPECT_EQ(dims, (Dims{2, 3, 2}));
  EXPECT_EQ(f.read_int64("/solid/mesh/connectivity", &dims), conn);
  EXPECT_EQ(dims, (Dims{2, 2}));
  EXPECT_EQ(f.read_int64("/solid/mesh/region", &dims),
            (std::vector<std::int64_t>{-7, 0, 7, 2147483647}));
  EXPECT_EQ(f.read("/solid/mesh/region"), (std::vector<double>{-7, 0, 7, 2147483647}));
  EXPECT_EQ(f.read("/gravity", &dims), std::vector<double>{9.81});
  EXPECT_TRUE(dims.empty());
  EXPECT_TRUE(f.read("/empty", &dims).empty());
  EXPECT_EQ(dims, (Dims{0}));
  EXPECT_TRUE(f.exists("/"));
  EXPECT_TRUE(f.exists("/solid"));
  EXPECT_TRUE(f.exists("/solid/mesh"));
  EXPECT_TRUE(f.exists("solid/mesh/connectivity"));
  EXPECT_FALSE(f.exists("/solid/velocity"));
  EXPECT_FALSE(f.exists("/fluid/pressure"));
  EXPECT_THROW(f.read_int64("/series"), Error);  // floating point is not integer data
  EXPECT_THROW(f.read_points("/table"), Error);
}

TEST_F(Hdf5FileTest, AttributesRoundTripAndReplace) {
  const auto path = dir() / "a.h5";
  {
    Hdf5File f = Hdf5File::create(path);
    f.write("/solid/displacement", std::vector<double>{1.0, 2.0, 3.0});
    f.create_group("/metadata/run");
    f.write_attribute("/", "valvesim_version", "0.1.0");
    f.write_attribute("/", "format_version", 1);
    f.write_attribute("/metadata/run", "dt [s]", 1e-4);
    f.write_attribute("/metadata/run", "dt [s]", 2.5e-5);  // replaces
    f.write_attribute("/solid/displacement", "unit", std::string("m"));
    f.write_attribute("/solid/displacement", "step", std::int64_t{1} << 40);
    f.write_attribute("/solid", "description", "leaflet displacement, \u00b5m \u2192 m");
    EXPECT_THROW(f.write_attribute("/no/such/object", "x", 1.0), Error);
    f.close();
  }
  Hdf5File f = Hdf5File::open_read(path);
  EXPECT_EQ(f.read_attribute_string("/", "valvesim_version"), "0.1.0");
  EXPECT_EQ(f.read_attribute_int64("/", "format_version"), 1);
  EXPECT_EQ(f.read_attribute_double("/", "format_version"), 1.0);
  EXPECT_EQ(f.read_attribute_double("/metadata/run", "dt [s]"), 2.5e-5);
  EXPECT_EQ(f.read_attribute_string("/solid/displacement", "unit"), "m");
  EXPECT_EQ(f.read_attribute_int64("/solid/displacement", "step"), std::int64_t{1} << 40);
  EXPECT_EQ(f.read_attribute_string("/solid", "description"),
            "leaflet displacement, \u00b5m \u2192 m");
  EXPECT_TRUE(f.has_attribute("/solid", "description"));
  EXPECT_FALSE(f.has_attribute("/solid", "unit"));
  EXPECT_THROW(f.read_attribute_double("/solid/displacement", "unit"), Error);
  EXPECT_THROW(f.read_attribute_string("/", "format_version"), Error);
  try {
    f.read_attribute_double("/solid", "nope");
    FAIL() << "expected valvesim::Error";
  } catch (const Error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path.string()), std::string::npos) << what;
    EXPECT_NE(what.find("nope"), std::string::npos) << what;
  }
}

TEST_F(Hdf5FileTest, AppendRowBuildsExtendibleTimeSeries) {
  const auto path = dir() / "probes.h5";
  const std::vector<std::vector<double>> rows = {
      {0.0, 1e-3, -2e-3}, {1e-4, 1.5e-3, -2.5e-3}, {2e-4, 0.1 + 0.2, 1.0 / 3.0}};
  {
    Hdf5File f = Hdf5File::create(path);
    for (const auto& r : rows) f.append_row("/probes/tip", r);
    f.write_attribute("/probes/tip", "columns", "t [s],ux [m],uy [m]");
    EXPECT_THROW(f.append_row("/probes/tip", {1.0, 2.0}), Error);  // wrong column count
    f.write("/fixed", std::vector<double>{1, 2, 3, 4}, Dims{2, 2});
    EXPECT_THROW(f.append_row("/fixed", {1.0, 2.0}), Error);  // not extendible
    EXPECT_THROW(f.append_row("/probes/empty", {}), std::invalid_argument);
    f.close();
  }
  Hdf5File f = Hdf5File::open_read(path);
  Dims dims;
  const std::vector<double> v = f.read("/probes/tip", &dims);
  EXPECT_EQ(dims, (Dims{3, 3}));
  std::vector<double> expected;
  for (const auto& r : rows) expected.insert(expected.end(), r.begin(), r.end());
  EXPECT_EQ(v, expected);
  EXPECT_EQ(f.read_attribute_string("/probes/tip", "columns"), "t [s],ux [m],uy [m]");
}

TEST_F(Hdf5FileTest, FinalFileAppearsOnlyOnClose) {
  const auto path = dir() / "out.h5";
  {
    Hdf5File f = Hdf5File::create(path);
    f.write("/x", std::vector<double>{1.0});
    f.flush();
    EXPECT_FALSE(std::filesystem::exists(path));
    const auto names = listing();
    ASSERT_EQ(names.size(), 1u);
    EXPECT_EQ(names[0].rfind("out.h5.tmp.", 0), 0u) << names[0];
    f.close();
    EXPECT_FALSE(f.is_open());
    EXPECT_THROW(f.write("/y", std::vector<double>{2.0}), std::logic_error);
  }
  EXPECT_EQ(listing(), std::vector<std::string>{"out.h5"});
  EXPECT_EQ(Hdf5File::open_read(path).read("/x"), std::vector<double>{1.0});
}

TEST_F(Hdf5FileTest, DestructorWithoutCloseDiscardsTheFile) {
  const auto path = dir() / "out.h5";
  {
    Hdf5File f = Hdf5File::create(path);
    f.write("/x", std::vector<double>{1.0, 2.0});
  }
  EXPECT_TRUE(listing().empty());
}

TEST_F(Hdf5FileTest, DatasetIsWrittenOnceAndReadOnlyFilesRefuseWrites) {
  const auto path = dir() / "once.h5";
  {
    Hdf5File f = Hdf5File::create(path);
    f.write("/solid/x", std::vector<double>{1.0});
    try {
      f.write("/solid/x", std::vector<double>{2.0});
      FAIL() << "expected valvesim::Error";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("/solid/x"), std::string::npos) << e.what();
    }
    EXPECT_THROW(f.write("/solid/x/y", std::vector<double>{2.0}), Error);  // x is a dataset
    EXPECT_THROW(f.write("/bad", std::vector<double>{1, 2, 3}, Dims{2, 2}), std::invalid_argument);
    f.close();
  }
  Hdf5File f = Hdf5File::open_read(path);
  EXPECT_THROW(f.write("/z", std::vector<double>{1.0}), Error);
  EXPECT_THROW(f.write_attribute("/", "a", 1.0), Error);
  EXPECT_EQ(f.read("/solid/x"), std::vector<double>{1.0});
}

void expect_open_error(const std::filesystem::path& path) {
  try {
    Hdf5File::open_read(path);
    ADD_FAILURE() << "expected valvesim::Error opening " << path;
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
    EXPECT_FALSE(e.fix().empty());
  }
}

TEST_F(Hdf5FileTest, MissingFileIsAnErrorNamingTheFile) { expect_open_error(dir() / "no.h5"); }

TEST_F(Hdf5FileTest, CorruptFileIsAnErrorNamingTheFile) {
  const auto garbage = dir() / "garbage.h5";
  spit(garbage, std::string(4096, 'x'));
  expect_open_error(garbage);

  const auto good = dir() / "good.h5";
  {
    Hdf5File f = Hdf5File::create(good);
    f.write("/x", std::vector<double>(1000, 1.0));
    f.close();
  }
  const auto truncated = dir() / "truncated.h5";
  spit(truncated, slurp(good).substr(0, 1000));
  expect_open_error(truncated);
}

TEST_F(Hdf5FileTest, MissingDatasetIsAnErrorNamingFileAndDataset) {
  const auto path = dir() / "d.h5";
  {
    Hdf5File f = Hdf5File::create(path);
    f.write("/solid/x", std::vector<double>{1.0});
    f.close();
  }
  Hdf5File f = Hdf5File::open_read(path);
  for (const char* name : {"/solid/velocity", "/solid"}) {
    try {
      f.read(name);
      ADD_FAILURE() << "expected valvesim::Error reading " << name;
    } catch (const Error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find(path.string()), std::string::npos) << what;
      EXPECT_NE(what.find(name), std::string::npos) << what;
    }
  }
}

TEST_F(Hdf5FileTest, UnwritableLocationIsAnErrorNamingThePath) {
  const auto path = blocker() / "results" / "x.h5";
  try {
    Hdf5File::create(path);
    FAIL() << "expected valvesim::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace valvesim::io
