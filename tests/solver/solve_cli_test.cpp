// `lightwell solve` end to end: every output file, read back with VTK's own reader.
#include "keep_outputs.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkXMLPolyDataReader.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace {

struct CliRun {
  int status;
  std::string output;
};

CliRun run(const std::string &args) {
  const fs::path log = fs::temp_directory_path() / ("lightwell_cli_" + std::to_string(::getpid()) + ".log");
  const std::string cmd = std::string(LIGHTWELL_BINARY) + " --quiet " + args + " > " + log.string() + " 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream in(log);
  std::stringstream ss;
  ss << in.rdbuf();
  fs::remove(log);
  return {WEXITSTATUS(rc), ss.str()};
}

class SolveCli : public ::testing::Test {
protected:
  void SetUp() override {
    out_ = fs::temp_directory_path() / ("lightwell_solve_" + std::to_string(::getpid()));
    fs::remove_all(out_);
  }
  void TearDown() override {
    lwtest::keep_outputs(out_);  // for the suite's NaN/Inf scan
    fs::remove_all(out_);
  }
  fs::path out_;
};

TEST_F(SolveCli, CornellBoxWritesEveryOutput) {
  const CliRun r = run("solve " + std::string(LIGHTWELL_DATA_DIR) + "/cornell-box/scene.json --max-edge 0.1 -o " +
                    out_.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("Eavg"), std::string::npos) << r.output;

  vtkNew<vtkXMLPolyDataReader> reader;
  reader->SetFileName((out_ / "solution.vtp").c_str());
  reader->Update();
  vtkPolyData *poly = reader->GetOutput();
  ASSERT_GT(poly->GetNumberOfCells(), 100);
  for (const char *name : {"radiosity_lm_m2", "luminance_cd_m2", "illuminance_lx", "reflectance", "emission_lm_m2",
                           "surface_id", "material_id", "patch_id", "area_m2"})
    EXPECT_NE(poly->GetCellData()->GetArray(name), nullptr) << name;
  for (const char *name : {"vertex_radiosity_lm_m2", "vertex_luminance_cd_m2"})
    EXPECT_NE(poly->GetPointData()->GetArray(name), nullptr) << name;
  // Luminance is B/π, in cd/m², for every patch.
  vtkDataArray *B = poly->GetCellData()->GetArray("radiosity_lm_m2");
  vtkDataArray *L = poly->GetCellData()->GetArray("luminance_cd_m2");
  for (vtkIdType i = 0; i < poly->GetNumberOfCells(); i += 37) {
    const double *b = B->GetTuple3(i);
    EXPECT_NEAR(L->GetTuple1(i), (0.2126 * b[0] + 0.7152 * b[1] + 0.0722 * b[2]) / M_PI, 1e-9);
  }

  std::ifstream csv(out_ / "grids" / "floor.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "x,y,z,nx,ny,nz,E_lx,E_direct_lx,E_indirect_lx");
  int rows = 0;
  for (std::string line; std::getline(csv, line);) ++rows;
  EXPECT_EQ(rows, 100);
  EXPECT_TRUE(fs::exists(out_ / "grids" / "floor.vtp"));
  EXPECT_TRUE(fs::exists(out_ / "solution.lwb"));

  std::ifstream rj(out_ / "report.json");
  const nlohmann::json rep = nlohmann::json::parse(rj);
  EXPECT_GT(rep["mesh"]["patches"].get<int>(), 100);
  EXPECT_GT(rep["solver"]["rays"].get<double>(), 0);
  EXPECT_TRUE(rep["solver"]["converged"].get<bool>());
  EXPECT_LT(rep["energy_lm"]["balance_relative_error"].get<double>(), 0.005);
  EXPECT_GT(rep["energy_lm"]["escaped"].get<double>(), 0);
  const auto &g = rep["grids"][0];
  EXPECT_EQ(g["name"], "floor");
  EXPECT_NEAR(g["U0"].get<double>(), g["E_min_lx"].get<double>() / g["E_avg_lx"].get<double>(), 1e-12);
  // Timings live apart, in timings.json, so that the report is the same from run to run.
  for (const char *k : {"stages", "total_seconds", "peak_memory_mib"}) EXPECT_FALSE(rep.contains(k)) << k;
  if (rep.contains("hierarchy")) {
    EXPECT_FALSE(rep["hierarchy"].contains("refine_seconds"));
  }
  std::ifstream tj(out_ / "timings.json");
  const nlohmann::json t = nlohmann::json::parse(tj);
  EXPECT_GT(t["stages"].size(), 3u);
  EXPECT_GT(t["total_seconds"].get<double>(), 0);
  EXPECT_GT(t["peak_memory_mib"].get<double>(), 1);
  for (const auto &f : fs::directory_iterator(out_)) EXPECT_EQ(f.path().string().find(".tmp"), std::string::npos);
}

TEST_F(SolveCli, OverBudgetDenseMethodFailsClearly) {
  const CliRun r = run("solve " + std::string(LIGHTWELL_DATA_DIR) +
                    "/cornell-box/scene.json --max-edge 0.1 --method gauss-seidel --memory-budget 0.0001 -o " +
                    out_.string());
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.output.find("memory"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out_ / "report.json"));
}

}  // namespace
