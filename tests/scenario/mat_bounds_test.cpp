// The MAT 5 bounds check, on files built byte by byte: arrays whose headers claim more elements than their data
// holds (what made matio ask for gigabytes), compressed ones, and a compression bomb; and real files written by
// matio, plain and compressed, pass.
#include "scenario/mat_bounds.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <zlib.h>

#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "scenario/demonstration_io.hpp"
#include "tests/support/error_of.hpp"
#include "tests/support/test_files.hpp"

namespace pma {
namespace {

using ::testing::HasSubstr;

std::string u32(std::uint32_t v) {
  return {static_cast<char>(v & 0xff), static_cast<char>(v >> 8 & 0xff), static_cast<char>(v >> 16 & 0xff),
          static_cast<char>(v >> 24 & 0xff)};
}

/// A data element: its tag, its data, padded to 8 bytes.
std::string element(std::uint32_t type, const std::string& data) {
  std::string e = u32(type) + u32(static_cast<std::uint32_t>(data.size())) + data;
  e.resize((e.size() + 7) / 8 * 8, '\0');
  return e;
}

/// An array (miMATRIX) of class `array_class` with the given dimensions, name "x" and class-specific body.
std::string matrix(std::uint32_t array_class, const std::vector<std::int32_t>& dims, const std::string& body) {
  std::string d;
  for (const std::int32_t v : dims) d += u32(static_cast<std::uint32_t>(v));
  const std::string data = element(6, u32(array_class) + u32(0)) + element(5, d) + element(1, "x") + body;
  return u32(14) + u32(static_cast<std::uint32_t>(data.size())) + data;
}

std::string doubles(std::size_t n) { return element(9, std::string(8 * n, '\0')); }

/// A struct body: the field name length (32), the names, then one array per element and field.
std::string struct_body(std::size_t fields, const std::string& arrays) {
  return u32(5 | 4u << 16) + u32(32) + element(1, std::string(32 * fields, 'f')) + arrays;
}

std::string mat_file(const std::string& elements) {
  std::string header(116, ' ');
  header.replace(0, 19, "MATLAB 5.0 MAT-file");
  return header + std::string(8, '\0') + std::string("\x00\x01", 2) + "IM" + elements;
}

std::string compressed(const std::string& data) {
  uLongf size = compressBound(static_cast<uLong>(data.size()));
  std::string out(size, '\0');
  EXPECT_EQ(compress(reinterpret_cast<Bytef*>(out.data()), &size, reinterpret_cast<const Bytef*>(data.data()),
                     static_cast<uLong>(data.size())),
            Z_OK);
  out.resize(size);
  return u32(15) + u32(static_cast<std::uint32_t>(out.size())) + out;
}

std::string error_of(const std::string& bytes, std::size_t max_inflated = kMaxInflatedMatBytes) {
  return testing_support::error_of<std::runtime_error>([&] { check_mat5_bounds(bytes, true, "f.mat", max_inflated); });
}

TEST(MatBounds, WellFormedArraysPass) {
  const std::string demo =
      matrix(2, {1, 1}, struct_body(2, matrix(6, {2, 3}, doubles(6)) + matrix(6, {1, 1}, doubles(1))));
  const std::string cell = matrix(1, {1, 2}, demo + demo);
  EXPECT_EQ(error_of(mat_file(cell)), "no error");
  EXPECT_EQ(error_of(mat_file(compressed(cell))), "no error");
  // Empty arrays, and a 0 x 0 double with no data element at all.
  EXPECT_EQ(error_of(mat_file(matrix(1, {0, 0}, "") + matrix(6, {0, 0}, "") + u32(14) + u32(0))), "no error");
}

// matio sizes a struct's field table from its dimensions before reading any field: 1 x 10^8 elements, 2 fields,
// in a few hundred bytes, is 2 x 10^8 sub-arrays that cannot be there.
TEST(MatBounds, AStructClaimingMoreElementsThanItsBytesIsRefused) {
  const std::string bytes = mat_file(matrix(2, {1, 100000000}, struct_body(2, matrix(6, {1, 1}, doubles(1)))));
  EXPECT_THAT(error_of(bytes), HasSubstr("f.mat: the data element at byte 128: an array of 100000000 elements "
                                         "(200000000 sub-arrays of at least 8 bytes each) in 72 bytes"));
}

TEST(MatBounds, ACellOrADoubleArrayClaimingMoreThanItsDataIsRefused) {
  EXPECT_THAT(
      error_of(mat_file(matrix(1, {1, 2147483647}, matrix(6, {1, 1}, doubles(1))))),
      HasSubstr("an array of 2147483647 elements (2147483647 sub-arrays of at least 8 bytes each) in 72 bytes"));
  // 1000 x 1000 doubles stored in 16 bytes; the product of the dimensions saturates instead of wrapping.
  EXPECT_THAT(error_of(mat_file(matrix(6, {1000, 1000}, doubles(2)))),
              HasSubstr("an array of 1000000 elements (1000000 values) stored in 16 bytes of 8-byte values"));
  EXPECT_THAT(error_of(mat_file(matrix(6, {65536, 65536, 65536, 65536, 65536}, doubles(1)))),
              HasSubstr("an array of 4611686018427387904 elements"));
  EXPECT_THAT(error_of(mat_file(matrix(6, {2, -1}, doubles(1)))), HasSubstr("expected dimensions >= 0, got -1"));
}

TEST(MatBounds, InsideACompressedVariableTheSameBoundsHoldAndTheInflatedPlaceIsNamed) {
  const std::string bytes = mat_file(compressed(matrix(1, {1, 1}, matrix(2, {1, 50000000}, struct_body(1, "")))));
  EXPECT_THAT(error_of(bytes), HasSubstr("f.mat: the compressed variable at byte 128, inflated byte 56: an array of "
                                         "50000000 elements (50000000 sub-arrays"));
}

TEST(MatBounds, ACompressionBombIsRefusedAtTheBound) {
  // 4 MiB of zeros compress to a few kilobytes; with a 1 MiB bound they are refused before they are all inflated.
  const std::string bytes = mat_file(compressed(matrix(9, {1, 1 << 22}, element(2, std::string(1 << 22, '\0')))));
  EXPECT_LT(bytes.size(), 10000u);
  EXPECT_THAT(error_of(bytes, 1 << 20), HasSubstr("compressed variables that inflate to more than 1048576 bytes"));
  EXPECT_EQ(error_of(bytes, 8 << 20), "no error");
  // Not zlib data at all.
  EXPECT_THAT(error_of(mat_file(u32(15) + u32(8) + "notzlib!")), HasSubstr("expected zlib data"));
}

TEST(MatBounds, ElementsThatDoNotFitTheirContainerAreRefused) {
  std::string m = matrix(6, {1, 1}, doubles(1));
  m.replace(4, 4, u32(4096));  // the array claims more bytes than the file has
  EXPECT_THAT(error_of(mat_file(m)), HasSubstr("truncated: the data element at byte 128 needs 4104 bytes"));
  // A sub-element longer than its array.
  std::string inner = matrix(6, {1, 1}, element(9, std::string(8, '\0')));
  inner.replace(inner.size() - 12, 4, u32(64));
  EXPECT_THAT(error_of(mat_file(inner)), HasSubstr("a data element of 64 bytes, but its container ends after 8"));
  // Classes a LASA file never holds (a function handle) are refused by name.
  EXPECT_THAT(error_of(mat_file(matrix(16, {1, 1}, ""))), HasSubstr("got class 16"));
}

// A header whose text says 7.3 (HDF5) over level-5 data: matio goes by the version field (0x0100), so the bounds
// check does too (the fuzzer's input that made matio ask for 3.7 GB).
TEST(MatBounds, AHeaderThatSays73OverLevel5DataIsCheckedAsLevel5) {
  testing_support::TempDir dir;
  std::string bytes = mat_file(matrix(2, {1, 100000000}, struct_body(2, matrix(6, {1, 1}, doubles(1)))));
  bytes.replace(0, 10, "MATLAB 7.3");
  const std::filesystem::path file = dir.write("says73.mat", bytes);
  EXPECT_THAT(testing_support::error_of<std::runtime_error>([&] { (void)load_lasa_mat(file); }),
              HasSubstr(file.string() + ": the data element at byte 128: an array of 100000000 elements"));
}

}  // namespace
}  // namespace pma
