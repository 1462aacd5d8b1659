#include "scenario/demonstration_io.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <matio.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

#include "plant/core/linear_ds.hpp"
#include "scenario/scenario.hpp"

namespace pma {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

/// Each test writes its files into its own directory (test name + pid), removed afterwards.
class DemonstrationFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) /
           ("pma_demo_io_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }

  fs::path write_text(const std::string& name, const std::string& text) const {
    const fs::path path = dir_ / name;
    std::ofstream(path) << text;
    return path;
  }

  /// The message of the std::runtime_error that load_demonstrations_csv throws for the given file content.
  std::string csv_error(const std::string& text, fs::path& path) const {
    path = write_text("bad.csv", text);
    try {
      (void)load_demonstrations_csv(path);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "no std::runtime_error thrown";
  }

  fs::path dir_;
};

std::vector<Demonstration> two_linear_demos() {
  Eigen::MatrixXd a(2, 2);
  a << -2.0, 1.0, -1.0, -3.0;
  const LinearDs ds(a, Eigen::Vector2d(0.6, 0.2));
  return rollout_demonstrations(ds, {Eigen::Vector2d(1.0 / 3.0, std::sqrt(2.0)), Eigen::Vector2d(-0.7, 0.1)}, 0.01, 40);
}

void expect_same_demos(const std::vector<Demonstration>& got, const std::vector<Demonstration>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_TRUE(got[i].pos == want[i].pos) << "demo " << i;
    EXPECT_TRUE(got[i].vel == want[i].vel) << "demo " << i;
    EXPECT_TRUE(got[i].t == want[i].t) << "demo " << i;
  }
}

// --------------------------------------------------------------------------------------------------------------
// CSV

TEST_F(DemonstrationFiles, CsvRoundTripIsExact) {
  const std::vector<Demonstration> demos = two_linear_demos();
  const fs::path path = dir_ / "demos.csv";
  save_demonstrations_csv(path, demos);
  std::ifstream in(path);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "demo,t,x0,x1,v0,v1");
  // 17 significant digits: doubles come back bit for bit.
  expect_same_demos(load_demonstrations_csv(path), demos);
}

TEST_F(DemonstrationFiles, CsvGroupsRowsByLabelInFileOrder) {
  const fs::path path = write_text("labels.csv",
                                   "demo, t, x0\n"
                                   "b, 0, 1\n"
                                   "a, 0, 5\n"
                                   "\n"
                                   "b, 1, 2\r\n"
                                   "a, 2, +7\n");
  const std::vector<Demonstration> demos = load_demonstrations_csv(path);
  ASSERT_EQ(demos.size(), 2u);
  EXPECT_EQ(demos[0].pos(0, 1), 2.0);  // label "b" appears first
  EXPECT_EQ(demos[1].t[1], 2.0);
  EXPECT_EQ(demos[1].pos(0, 1), 7.0);
  EXPECT_EQ(demos[1].vel(0, 0), 1.0);  // (7 - 5) / (2 - 0), two samples: both ends one-sided
}

TEST_F(DemonstrationFiles, CsvFiniteDifferencesOfQuadraticPathByHand) {
  // x0 = t^2, x1 = 3t - t^2 on the non-uniform grid t = 0, 0.5, 1, 2.
  const fs::path path = write_text("quadratic.csv",
                                   "demo,t,x0,x1\n"
                                   "0,0,0,0\n"
                                   "0,0.5,0.25,1.25\n"
                                   "0,1,1,2\n"
                                   "0,2,4,2\n");
  const std::vector<Demonstration> demos = load_demonstrations_csv(path);
  ASSERT_EQ(demos.size(), 1u);
  const Eigen::MatrixXd& v = demos[0].vel;
  ASSERT_EQ(v.cols(), 4);
  // Inside: the parabola through three samples is the path itself, so v = (2t, 3 - 2t) exactly:
  //   t = 0.5: (1, 2);  t = 1: (2, 1).
  EXPECT_NEAR(v(0, 1), 1.0, 1e-15);
  EXPECT_NEAR(v(1, 1), 2.0, 1e-15);
  EXPECT_NEAR(v(0, 2), 2.0, 1e-15);
  EXPECT_NEAR(v(1, 2), 1.0, 1e-15);
  // Ends, one-sided: (0.25 - 0)/0.5 = 0.5, (1.25 - 0)/0.5 = 2.5;  (4 - 1)/1 = 3, (2 - 2)/1 = 0.
  EXPECT_NEAR(v(0, 0), 0.5, 1e-15);
  EXPECT_NEAR(v(1, 0), 2.5, 1e-15);
  EXPECT_NEAR(v(0, 3), 3.0, 1e-15);
  EXPECT_NEAR(v(1, 3), 0.0, 1e-15);
}

TEST_F(DemonstrationFiles, CsvUniformGridUsesTheCentralDifference) {
  const fs::path path = write_text("uniform.csv", "demo,t,x0\n0,0,1\n0,0.1,4\n0,0.2,2\n");
  const std::vector<Demonstration> demos = load_demonstrations_csv(path);
  EXPECT_NEAR(demos[0].vel(0, 1), (2.0 - 1.0) / 0.2, 1e-12);
}

TEST_F(DemonstrationFiles, CsvMissingFileNamesTheFile) {
  const fs::path path = dir_ / "does_not_exist.csv";
  try {
    (void)load_demonstrations_csv(path);
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr(path.string()));
  }
}

TEST_F(DemonstrationFiles, CsvBadHeader) {
  fs::path path;
  const std::string message = csv_error("demo,t,x,y\n0,0,1,2\n", path);
  EXPECT_THAT(message, HasSubstr(path.string() + ":1:"));
  EXPECT_THAT(message, HasSubstr("demo,t,x0"));
  EXPECT_THAT(csv_error("demo,t,x0,x1,v0\n", path), HasSubstr(path.string() + ":1:"));  // v0 without v1
  EXPECT_THAT(csv_error("", path), HasSubstr(path.string() + ":1:"));
}

TEST_F(DemonstrationFiles, CsvWrongColumnCount) {
  fs::path path;
  const std::string message = csv_error("demo,t,x0,x1\n0,0,1,2\n0,1,2\n", path);
  EXPECT_THAT(message, HasSubstr(path.string() + ":3:"));
  EXPECT_THAT(message, HasSubstr("expected 4"));
}

TEST_F(DemonstrationFiles, CsvNonNumericCellNamesLineAndColumn) {
  fs::path path;
  const std::string message = csv_error("demo,t,x0,x1\n0,0,1,2\n0,1,2,3\n0,2,abc,4\n", path);
  EXPECT_THAT(message, HasSubstr(path.string() + ":4:"));
  EXPECT_THAT(message, HasSubstr("'x0'"));
  EXPECT_THAT(message, HasSubstr("'abc'"));
  EXPECT_THAT(csv_error("demo,t,x0\n0,0,1.5x\n", path), HasSubstr(path.string() + ":2:"));
  EXPECT_THAT(csv_error("demo,t,x0\n0,,1\n", path), HasSubstr(path.string() + ":2:"));
}

TEST_F(DemonstrationFiles, CsvNonFiniteValue) {
  fs::path path;
  std::string message = csv_error("demo,t,x0\n0,0,1\n0,1,nan\n", path);
  EXPECT_THAT(message, HasSubstr(path.string() + ":3:"));
  EXPECT_THAT(message, HasSubstr("finite"));
  message = csv_error("demo,t,x0\n0,0,1\n0,1,2\n0,inf,3\n", path);
  EXPECT_THAT(message, HasSubstr(path.string() + ":4:"));
  EXPECT_THAT(message, HasSubstr("'t'"));
  EXPECT_THAT(csv_error("demo,t,x0\n0,0,1e999\n", path), HasSubstr(path.string() + ":2:"));
}

TEST_F(DemonstrationFiles, CsvNonIncreasingTime) {
  fs::path path;
  const std::string message = csv_error("demo,t,x0\n0,0,1\n1,0,1\n0,0.5,2\n1,0.5,2\n0,0.5,3\n", path);
  EXPECT_THAT(message, HasSubstr(path.string() + ":6:"));
  EXPECT_THAT(message, HasSubstr("line 4"));
  EXPECT_THAT(message, HasSubstr("strictly increasing"));
}

TEST_F(DemonstrationFiles, CsvSingleRowDemo) {
  fs::path path;
  const std::string message = csv_error("demo,t,x0\n0,0,1\n0,1,2\n1,0,5\n", path);
  EXPECT_THAT(message, HasSubstr(path.string() + ":4:"));
  EXPECT_THAT(message, HasSubstr("at least 2"));
  EXPECT_THAT(csv_error("demo,t,x0\n\n", path), HasSubstr("no data rows"));
}

TEST_F(DemonstrationFiles, CsvSaveRejectsInvalidInput) {
  EXPECT_THROW(save_demonstrations_csv(dir_ / "x.csv", {}), std::invalid_argument);
  std::vector<Demonstration> demos = two_linear_demos();
  demos[1].t[3] = demos[1].t[2];
  EXPECT_THROW(save_demonstrations_csv(dir_ / "x.csv", demos), std::invalid_argument);
  EXPECT_THROW(save_demonstrations_csv(dir_ / "no_such_dir" / "x.csv", two_linear_demos()), std::runtime_error);
}

// --------------------------------------------------------------------------------------------------------------
// LASA .mat

/// One demos{i} entry; every field is written as a double matrix of exactly the given shape.
struct MatDemo {
  Eigen::MatrixXd pos;
  Eigen::MatrixXd vel;
  Eigen::MatrixXd t;
  Eigen::MatrixXd dt;
};

matvar_t* double_var(const char* name, const Eigen::MatrixXd& m) {
  std::size_t dims[2] = {static_cast<std::size_t>(m.rows()), static_cast<std::size_t>(m.cols())};
  // opt 0: matio copies the data, and Mat_VarFree of the parent frees the copy.
  return Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, const_cast<double*>(m.data()), 0);
}

/// Writes demos in the LASA layout: a 1 x N cell array `var_name` of 1x1 structs with fields pos, vel, t, dt.
void write_lasa_mat(const fs::path& path, const std::vector<MatDemo>& demos, const char* var_name = "demos",
                    matio_compression compression = MAT_COMPRESSION_NONE) {
  mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5);
  ASSERT_NE(mat, nullptr);
  std::size_t cell_dims[2] = {1, demos.size()};
  matvar_t* cell = Mat_VarCreate(var_name, MAT_C_CELL, MAT_T_CELL, 2, cell_dims, nullptr, 0);
  ASSERT_NE(cell, nullptr);
  const char* fields[4] = {"pos", "vel", "t", "dt"};
  for (std::size_t i = 0; i < demos.size(); ++i) {
    std::size_t struct_dims[2] = {1, 1};
    matvar_t* s = Mat_VarCreateStruct(nullptr, 2, struct_dims, fields, 4);
    ASSERT_NE(s, nullptr);
    Mat_VarSetStructFieldByName(s, "pos", 0, double_var("pos", demos[i].pos));
    Mat_VarSetStructFieldByName(s, "vel", 0, double_var("vel", demos[i].vel));
    Mat_VarSetStructFieldByName(s, "t", 0, double_var("t", demos[i].t));
    Mat_VarSetStructFieldByName(s, "dt", 0, double_var("dt", demos[i].dt));
    Mat_VarSetCell(cell, static_cast<int>(i), s);
  }
  EXPECT_EQ(Mat_VarWrite(mat, cell, compression), 0);
  Mat_VarFree(cell);
  Mat_Close(mat);
}

std::vector<MatDemo> lasa_like_demos() {
  std::vector<MatDemo> out;
  for (const Demonstration& d : two_linear_demos()) {
    out.push_back(MatDemo{d.pos, d.vel, d.t.transpose(), Eigen::MatrixXd::Constant(1, 1, 0.01)});
  }
  return out;
}

std::string mat_error(const fs::path& path) {
  try {
    (void)load_lasa_mat(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "no std::runtime_error thrown";
}

TEST_F(DemonstrationFiles, LasaMatRoundTrip) {
  const fs::path path = dir_ / "lasa.mat";
  write_lasa_mat(path, lasa_like_demos());
  expect_same_demos(load_lasa_mat(path), two_linear_demos());
  // Compressed, as MATLAB writes the data set's files: the bounds check inflates and walks them too.
  const fs::path zipped = dir_ / "lasa_zlib.mat";
  write_lasa_mat(zipped, lasa_like_demos(), "demos", MAT_COMPRESSION_ZLIB);
  ASSERT_LT(fs::file_size(zipped), fs::file_size(path));
  expect_same_demos(load_lasa_mat(zipped), two_linear_demos());
}

TEST_F(DemonstrationFiles, LasaMatWrongFieldShapeNamesTheField) {
  std::vector<MatDemo> demos = lasa_like_demos();
  demos[1].vel = Eigen::MatrixXd::Zero(3, demos[1].pos.cols());
  const fs::path path = dir_ / "bad_vel.mat";
  write_lasa_mat(path, demos);
  const std::string message = mat_error(path);
  EXPECT_THAT(message, HasSubstr(path.string()));
  EXPECT_THAT(message, HasSubstr("demos{2}.vel"));
  EXPECT_THAT(message, HasSubstr("3x40"));

  demos = lasa_like_demos();
  demos[0].t = demos[0].t.leftCols(10);
  write_lasa_mat(path, demos);
  EXPECT_THAT(mat_error(path), HasSubstr("demos{1}.t"));

  demos = lasa_like_demos();
  demos[0].dt = Eigen::MatrixXd::Zero(1, 2);
  write_lasa_mat(path, demos);
  EXPECT_THAT(mat_error(path), HasSubstr("demos{1}.dt"));
}

TEST_F(DemonstrationFiles, LasaMatBadValuesNameTheField) {
  std::vector<MatDemo> demos = lasa_like_demos();
  demos[1].pos(0, 5) = std::nan("");
  const fs::path path = dir_ / "bad_values.mat";
  write_lasa_mat(path, demos);
  EXPECT_THAT(mat_error(path), HasSubstr("demos{2}.pos"));
  demos = lasa_like_demos();
  demos[0].t(0, 7) = demos[0].t(0, 6);
  write_lasa_mat(path, demos);
  EXPECT_THAT(mat_error(path), HasSubstr("demos{1}.t"));
  demos = lasa_like_demos();
  demos[0].dt(0, 0) = -0.01;
  write_lasa_mat(path, demos);
  EXPECT_THAT(mat_error(path), HasSubstr("demos{1}.dt"));
}

TEST_F(DemonstrationFiles, LasaMatMissingVariableOrFile) {
  const fs::path path = dir_ / "other.mat";
  write_lasa_mat(path, lasa_like_demos(), "trajectories");
  std::string message = mat_error(path);
  EXPECT_THAT(message, HasSubstr(path.string()));
  EXPECT_THAT(message, HasSubstr("'demos'"));
  const fs::path missing = dir_ / "missing.mat";
  message = mat_error(missing);
  EXPECT_THAT(message, HasSubstr(missing.string()));
  const fs::path not_mat = write_text("not_mat.mat", "demo,t,x0\n");
  EXPECT_THAT(mat_error(not_mat), HasSubstr(not_mat.string()));
}

TEST_F(DemonstrationFiles, LasaMatMissingFieldAndWrongClass) {
  const fs::path path = dir_ / "no_dt.mat";
  {
    mat_t* mat = Mat_CreateVer(path.c_str(), nullptr, MAT_FT_MAT5);
    ASSERT_NE(mat, nullptr);
    std::size_t cell_dims[2] = {1, 1};
    matvar_t* cell = Mat_VarCreate("demos", MAT_C_CELL, MAT_T_CELL, 2, cell_dims, nullptr, 0);
    const char* fields[3] = {"pos", "vel", "t"};
    std::size_t struct_dims[2] = {1, 1};
    matvar_t* s = Mat_VarCreateStruct(nullptr, 2, struct_dims, fields, 3);
    const MatDemo demo = lasa_like_demos()[0];
    Mat_VarSetStructFieldByName(s, "pos", 0, double_var("pos", demo.pos));
    Mat_VarSetStructFieldByName(s, "vel", 0, double_var("vel", demo.vel));
    Mat_VarSetStructFieldByName(s, "t", 0, double_var("t", demo.t));
    Mat_VarSetCell(cell, 0, s);
    ASSERT_EQ(Mat_VarWrite(mat, cell, MAT_COMPRESSION_NONE), 0);
    Mat_VarFree(cell);
    Mat_Close(mat);
  }
  std::string message = mat_error(path);
  EXPECT_THAT(message, HasSubstr("demos{1}"));
  EXPECT_THAT(message, HasSubstr("'dt'"));

  const fs::path not_cell = dir_ / "not_cell.mat";
  {
    mat_t* mat = Mat_CreateVer(not_cell.c_str(), nullptr, MAT_FT_MAT5);
    ASSERT_NE(mat, nullptr);
    const Eigen::MatrixXd m = Eigen::MatrixXd::Zero(2, 3);
    matvar_t* var = double_var("demos", m);
    ASSERT_EQ(Mat_VarWrite(mat, var, MAT_COMPRESSION_NONE), 0);
    Mat_VarFree(var);
    Mat_Close(mat);
  }
  message = mat_error(not_cell);
  EXPECT_THAT(message, HasSubstr("cell array"));
  EXPECT_THAT(message, HasSubstr("double"));
}

TEST_F(DemonstrationFiles, LasaMatEmptyOrOtherDataIsNotAMatFile) {
  const fs::path empty = write_text("empty.mat", "");
  EXPECT_EQ(mat_error(empty), empty.string() + ": not a MAT file: the file is empty");
  const fs::path text = write_text("text.mat", "demo,t,x0\n0,0,1\n");
  EXPECT_THAT(mat_error(text), HasSubstr(text.string() + ": not a MAT file: expected the 128-byte header"));
  EXPECT_THAT(mat_error(text), HasSubstr("got 16 bytes"));
}

TEST_F(DemonstrationFiles, LasaMatTruncatedIsSaidSo) {
  const fs::path whole = dir_ / "whole.mat";
  write_lasa_mat(whole, lasa_like_demos());
  std::ifstream in(whole, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_GT(bytes.size(), 1000u);
  // Cut inside the variable, and inside the tag of its element (4 bytes of 8).
  for (const std::size_t keep : {bytes.size() / 2, std::size_t{132}}) {
    const fs::path cut = dir_ / ("cut_" + std::to_string(keep) + ".mat");
    std::ofstream(cut, std::ios::binary) << bytes.substr(0, keep);
    const std::string message = mat_error(cut);
    EXPECT_THAT(message, HasSubstr(cut.string() + ": truncated: ")) << keep;
    EXPECT_THAT(message, Not(HasSubstr("'demos'"))) << keep;
    EXPECT_THAT(message, Not(HasSubstr("field"))) << keep;
  }
  EXPECT_THAT(mat_error(dir_ / ("cut_" + std::to_string(bytes.size() / 2) + ".mat")),
              HasSubstr("the data element at byte 128 needs " + std::to_string(bytes.size() - 128) +
                        " bytes, the file ends after " + std::to_string(bytes.size() / 2 - 128)));
  EXPECT_THAT(mat_error(dir_ / "cut_132.mat"), HasSubstr("the file ends 4 bytes into the tag"));
}

TEST_F(DemonstrationFiles, AMatFileIsReadAsOneWhateverTheCaseOfItsExtension) {
  const fs::path upper = dir_ / "Angle.MAT";
  write_lasa_mat(upper, lasa_like_demos());
  expect_same_demos(load_demonstrations(upper), two_linear_demos());
  // By its header, whatever its name; a CSV file by its content.
  const fs::path renamed = dir_ / "angle.dat";
  fs::copy_file(upper, renamed);
  expect_same_demos(load_demonstrations(renamed), two_linear_demos());
  const fs::path csv = dir_ / "demos.CSV";
  save_demonstrations_csv(csv, two_linear_demos());
  expect_same_demos(load_demonstrations(csv), two_linear_demos());
  // The CSV reader, given a MAT file or other binary data, says so and never echoes the bytes.
  std::string message;
  try {
    (void)load_demonstrations_csv(upper);
  } catch (const std::runtime_error& e) {
    message = e.what();
  }
  EXPECT_THAT(message, HasSubstr(upper.string() + ":1: this is a MATLAB MAT file, not CSV"));
  EXPECT_THAT(message, Not(HasSubstr("MAT-file")));
  fs::path path;
  EXPECT_THAT(csv_error(std::string("\x01\x02\xfe", 3) + std::string(1, '\0') + "abc\n", path),
              HasSubstr(":1: bad header (binary data, 7 bytes before the first newline)"));
  // Through a scenario: a demonstration reference read from Angle.MAT.
  const Scenario s = load_scenario(write_text("s.yaml", "reference: {type: demonstration, path: Angle.MAT}\n"));
  EXPECT_TRUE(s.reference_samples.col(0).isApprox(two_linear_demos()[0].pos.col(0), 1e-15));
}

}  // namespace
}  // namespace pma
