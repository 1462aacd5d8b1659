#pragma once
/// @file
/// What the fuzz targets share: typed values taken from the fuzzer's bytes, and files written for the loaders that
/// read a path (docs/hardening.md, "Fuzzing").

#include <unistd.h>
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

namespace pma::fuzz {

/// Takes typed values from the front of the input; once it is used up every value is zero (or empty), so a target
/// never reads past the bytes it was given.
class Bytes {
 public:
  Bytes(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}

  [[nodiscard]] bool empty() const { return size_ == 0; }
  [[nodiscard]] std::size_t left() const { return size_; }

  std::uint8_t byte() {
    if (size_ == 0) return 0;
    --size_;
    return *data_++;
  }
  template <class T>
  T raw() {
    T value{};
    const std::size_t n = std::min(sizeof(T), size_);
    std::memcpy(&value, data_, n);
    data_ += n;
    size_ -= n;
    return value;
  }
  /// An integer in [lo, hi].
  std::int64_t in_range(std::int64_t lo, std::int64_t hi) {
    const auto span = static_cast<std::uint64_t>(hi - lo) + 1;
    const auto r = raw<std::uint64_t>();
    return span == 0 ? static_cast<std::int64_t>(r) : lo + static_cast<std::int64_t>(r % span);
  }
  /// A double that is often one of the values a check must treat with care (0, -0, 1, NaN, +-Inf, huge, tiny).
  double number() {
    static constexpr double kSpecial[] = {0.0, -0.0, 1.0, -1.0, 0.5, 1e-300, 1e300, -1e300, 2.0, 100.0};
    const std::uint8_t kind = byte();
    if (kind < 16) return kSpecial[kind % 10];
    if (kind < 24)
      return kind % 2 == 0 ? std::numeric_limits<double>::infinity() : -std::numeric_limits<double>::infinity();
    if (kind < 32) return std::numeric_limits<double>::quiet_NaN();
    if (kind < 128) return static_cast<double>(static_cast<std::int8_t>(byte())) / 8.0;
    return raw<double>();
  }
  /// The rest of the input as text.
  std::string rest() {
    std::string text(reinterpret_cast<const char*>(data_), size_);
    data_ += size_;
    size_ = 0;
    return text;
  }

 private:
  const std::uint8_t* data_;
  std::size_t size_;
};

/// A folder of this process for the files a target writes (the loaders read paths), made once.
inline const std::filesystem::path& scratch_dir() {
  static const std::filesystem::path dir = [] {
    std::filesystem::path p = std::filesystem::temp_directory_path() / ("pma-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(p);
    return p;
  }();
  return dir;
}

/// Writes bytes to scratch_dir()/name and returns the path.
inline std::filesystem::path write_file(const std::string& name, std::string_view bytes) {
  const std::filesystem::path path = scratch_dir() / name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  out.close();
  if (!out) {
    std::fprintf(stderr, "fuzz: cannot write %s\n", path.c_str());
    std::abort();
  }
  return path;
}

/// An invariant of the code under test is broken: report it and crash, so that the fuzzer keeps the input.
[[noreturn]] inline void broken(const std::string& what) {
  std::fprintf(stderr, "fuzz: invariant broken: %s\n", what.c_str());
  std::abort();
}

}  // namespace pma::fuzz
