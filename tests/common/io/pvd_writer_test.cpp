#include "common/io/pvd_writer.hpp"

#include <gtest/gtest.h>
#include <vtkNew.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLDataParser.h>

#include <cstdlib>
#include <string>

#include "common/core/error.hpp"
#include "common/io/vtu_writer.hpp"
#include "tests/common/io/temp_folder.hpp"

namespace valvesim::io {
namespace {

using PvdWriterTest = testing::TempFolderTest;

struct ParsedEntry {
  double time;
  std::string part;
  std::string file;
};

// Reads a .pvd with VTK's XML parser (expat): an independent check that the file is
// well-formed XML of the collection format ParaView reads.
std::vector<ParsedEntry> parse_with_vtk(const std::filesystem::path& pvd) {
  vtkNew<vtkXMLDataParser> parser;
  parser->SetFileName(pvd.c_str());
  EXPECT_EQ(parser->Parse(), 1) << "not well-formed XML: " << pvd;
  vtkXMLDataElement* root = parser->GetRootElement();
  std::vector<ParsedEntry> out;
  if (root == nullptr) {
    ADD_FAILURE() << "no root element";
    return out;
  }
  EXPECT_STREQ(root->GetName(), "VTKFile");
  EXPECT_STREQ(root->GetAttribute("type"), "Collection");
  EXPECT_STREQ(root->GetAttribute("version"), "0.1");
  EXPECT_EQ(root->GetNumberOfNestedElements(), 1);
  vtkXMLDataElement* collection = root->GetNestedElement(0);
  EXPECT_STREQ(collection->GetName(), "Collection");
  for (int i = 0; i < collection->GetNumberOfNestedElements(); ++i) {
    vtkXMLDataElement* ds = collection->GetNestedElement(i);
    EXPECT_STREQ(ds->GetName(), "DataSet");
    out.push_back({std::strtod(ds->GetAttribute("timestep"), nullptr), ds->GetAttribute("part"),
                   ds->GetAttribute("file")});
  }
  return out;
}

UnstructuredGrid one_triangle(double time) {
  UnstructuredGrid g;
  g.points = Eigen::Matrix3Xd::Identity(3, 3);
  g.add_cell(vtk_cell::kTriangle, {0, 1, 2});
  g.time = time;
  return g;
}

std::filesystem::path write_step(const std::filesystem::path& folder, int step, double time) {
  const auto path = folder / "fields" / ("step_" + std::to_string(step) + ".vtu");
  write_vtu(path, one_triangle(time));
  return path;
}

const double kTimes[3] = {0.0, 0.1, 0.1 + 0.2};  // 0.30000000000000004 needs 17 digits

TEST_F(PvdWriterTest, ThreeAddsGiveValidCollectionWithRelativePaths) {
  const auto pvd_path = dir() / "results" / "leaflets.pvd";
  PvdWriter pvd(pvd_path);
  EXPECT_TRUE(parse_with_vtk(pvd_path).empty());  // valid (empty) series from the start
  for (int s = 0; s < 3; ++s) {
    pvd.add(kTimes[s], write_step(dir() / "results", s, kTimes[s]));
    EXPECT_EQ(parse_with_vtk(pvd_path).size(), static_cast<std::size_t>(s + 1));  // valid each time
  }
  const auto entries = parse_with_vtk(pvd_path);
  ASSERT_EQ(entries.size(), 3u);
  for (int s = 0; s < 3; ++s) {
    EXPECT_EQ(entries[s].time, kTimes[s]);  // exact through 17 digits
    EXPECT_EQ(entries[s].part, "0");
    EXPECT_EQ(entries[s].file, "fields/step_" + std::to_string(s) + ".vtu");
    // The relative path resolves from the .pvd's folder to the dataset written.
    EXPECT_TRUE(std::filesystem::exists(pvd_path.parent_path() / entries[s].file));
  }
  EXPECT_NE(slurp(pvd_path).find("timestep=\"0.30000000000000004\""), std::string::npos);
  EXPECT_EQ(listing(dir() / "results"), (std::vector<std::string>{"fields", "leaflets.pvd"}));
}

TEST_F(PvdWriterTest, DatasetInParentFolderAndAbsolutePath) {
  const auto pvd_path = dir() / "series" / "a.pvd";
  PvdWriter pvd(pvd_path);
  pvd.add(1.0, std::filesystem::absolute(write_step(dir(), 7, 1.0)));
  ASSERT_EQ(pvd.entries().size(), 1u);
  EXPECT_EQ(pvd.entries()[0].file, "../fields/step_7.vtu");
  EXPECT_EQ(parse_with_vtk(pvd_path)[0].file, "../fields/step_7.vtu");
}

TEST_F(PvdWriterTest, ResumeDropsEntriesAfterRestartTime) {
  const auto pvd_path = dir() / "s.pvd";
  {
    PvdWriter pvd(pvd_path);
    for (int s = 0; s < 3; ++s) pvd.add(kTimes[s], write_step(dir(), s, kTimes[s]));
  }
  PvdWriter resumed = PvdWriter::resume(pvd_path, 0.1);
  ASSERT_EQ(resumed.entries().size(), 2u);
  EXPECT_EQ(resumed.entries()[1].time, 0.1);
  EXPECT_EQ(resumed.entries()[1].file, "fields/step_1.vtu");
  auto on_disk = parse_with_vtk(pvd_path);  // rewritten at once
  ASSERT_EQ(on_disk.size(), 2u);

  resumed.add(0.2, write_step(dir(), 3, 0.2));
  on_disk = parse_with_vtk(pvd_path);
  ASSERT_EQ(on_disk.size(), 3u);
  EXPECT_EQ(on_disk[2].time, 0.2);
  EXPECT_EQ(on_disk[2].file, "fields/step_3.vtu");

  // Without a restart time everything is kept.
  EXPECT_EQ(PvdWriter::resume(pvd_path).entries().size(), 3u);
}

TEST_F(PvdWriterTest, TimesMustIncrease) {
  const auto pvd_path = dir() / "s.pvd";
  PvdWriter pvd(pvd_path);
  pvd.add(0.5, write_step(dir(), 0, 0.5));
  EXPECT_THROW(pvd.add(0.5, write_step(dir(), 1, 0.5)), Error);
  EXPECT_THROW(pvd.add(0.25, write_step(dir(), 2, 0.25)), Error);
  EXPECT_THROW(pvd.add(std::nan(""), write_step(dir(), 3, 1.0)), Error);
  EXPECT_EQ(pvd.entries().size(), 1u);
  EXPECT_EQ(parse_with_vtk(pvd_path).size(), 1u);
}

TEST_F(PvdWriterTest, MissingDatasetIsRejectedAndFileUnchanged) {
  const auto pvd_path = dir() / "s.pvd";
  PvdWriter pvd(pvd_path);
  pvd.add(0.0, write_step(dir(), 0, 0.0));
  const std::string before = slurp(pvd_path);
  try {
    pvd.add(1.0, dir() / "fields" / "never_written.vtu");
    FAIL() << "expected valvesim::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("never_written.vtu"), std::string::npos) << e.what();
  }
  EXPECT_EQ(slurp(pvd_path), before);
}

TEST_F(PvdWriterTest, ResumeMissingOrCorruptFileIsAnErrorNamingTheFile) {
  const auto missing = dir() / "missing.pvd";
  try {
    PvdWriter::resume(missing, 1.0);
    FAIL() << "expected valvesim::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(missing.string()), std::string::npos) << e.what();
  }
  const auto corrupt = dir() / "corrupt.pvd";
  spit(corrupt,
       "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\">\n"
       "  <Collection>\n    <DataSet timestep=\"abc\" part=\"0\" file=\"x.vtu\"/>\n"
       "  </Collection>\n</VTKFile>\n");
  try {
    PvdWriter::resume(corrupt, 1.0);
    FAIL() << "expected valvesim::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(corrupt.string()), std::string::npos) << e.what();
  }
  spit(corrupt,
       "<VTKFile type=\"Collection\"><Collection><DataSet timestep=\"0\" file=\"a.vtu\"/>");
  EXPECT_THROW(PvdWriter::resume(corrupt, 1.0), Error);  // truncated
  spit(corrupt, "<VTKFile type=\"UnstructuredGrid\"></VTKFile>");
  EXPECT_THROW(PvdWriter::resume(corrupt, 1.0), Error);
  // A failed resume loses nothing: the file is left as it was.
  EXPECT_EQ(slurp(corrupt), "<VTKFile type=\"UnstructuredGrid\"></VTKFile>");
}

TEST_F(PvdWriterTest, UnwritableLocationIsAnErrorNamingThePath) {
  const auto pvd_path = blocker() / "series.pvd";
  try {
    PvdWriter pvd(pvd_path);
    FAIL() << "expected valvesim::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(pvd_path.string()), std::string::npos) << e.what();
  }
}

TEST_F(PvdWriterTest, SpecialCharactersInFileNamesAreEscaped) {
  const auto pvd_path = dir() / "s.pvd";
  const auto data = dir() / "a&b <c>.vtu";
  write_vtu(data, one_triangle(0.0));
  {
    PvdWriter pvd(pvd_path);
    pvd.add(0.0, data);
  }
  EXPECT_EQ(parse_with_vtk(pvd_path)[0].file, "a&b <c>.vtu");
  EXPECT_EQ(PvdWriter::resume(pvd_path).entries()[0].file, "a&b <c>.vtu");
}

}  // namespace
}  // namespace valvesim::io
