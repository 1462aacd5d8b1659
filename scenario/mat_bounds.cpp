#include "scenario/mat_bounds.hpp"

#include <zlib.h>

#include <cstdint>
#include <stdexcept>

namespace pma {
namespace {

// MAT 5 data types and array classes (MATLAB's "MAT-File Format", level 5).
constexpr std::uint32_t kMiInt32 = 5, kMiUint32 = 6, kMiMatrix = 14, kMiCompressed = 15;
constexpr std::uint32_t kCellClass = 1, kStructClass = 2, kObjectClass = 3, kCharClass = 4, kSparseClass = 5,
                        kUint64Class = 15;
constexpr std::uint32_t kComplexFlag = 0x0800;
constexpr int kMaxRank = 32;
constexpr int kMaxDepth = 32;  // cells and structs inside cells and structs
constexpr std::size_t kTagBytes = 8;

/// The size in bytes of one value of a numeric data type, 0 for a type that holds no values of its own.
std::size_t value_bytes(std::uint32_t type) {
  switch (type) {
    case 1:   // miINT8
    case 2:   // miUINT8
    case 16:  // miUTF8
      return 1;
    case 3:   // miINT16
    case 4:   // miUINT16
    case 17:  // miUTF16
      return 2;
    case 5:   // miINT32
    case 6:   // miUINT32
    case 7:   // miSINGLE
    case 18:  // miUTF32
      return 4;
    case 9:   // miDOUBLE
    case 12:  // miINT64
    case 13:  // miUINT64
      return 8;
    default: return 0;
  }
}

/// One data element: its type, its data [data, data + size) in the buffer, and where the next element starts.
struct Element {
  std::uint32_t type = 0;
  std::size_t at = 0, data = 0, size = 0, next = 0;
};

/// Reads the elements of one buffer (the file, or one inflated variable), naming their place in messages.
class Walker {
 public:
  /// `file`: the file, for truncation messages; `where`: the prefix of other messages, the byte follows.
  Walker(std::string_view bytes, bool little, std::string file, std::string where)
      : b_(bytes), little_(little), file_(std::move(file)), where_(std::move(where)) {}

  [[noreturn]] void fail(std::size_t at, const std::string& what) const {
    throw std::runtime_error(where_ + std::to_string(at) + ": " + what);
  }

  std::uint32_t u32(std::size_t at) const {
    const auto* p = reinterpret_cast<const unsigned char*>(b_.data() + at);
    return little_ ? static_cast<std::uint32_t>(p[0]) | static_cast<std::uint32_t>(p[1]) << 8 |
                         static_cast<std::uint32_t>(p[2]) << 16 | static_cast<std::uint32_t>(p[3]) << 24
                   : static_cast<std::uint32_t>(p[0]) << 24 | static_cast<std::uint32_t>(p[1]) << 16 |
                         static_cast<std::uint32_t>(p[2]) << 8 | static_cast<std::uint32_t>(p[3]);
  }

  /// The element at `at`, which must lie within [at, end). Compressed elements are not padded; others are, to 8.
  /// `file_level`: an element of the file itself, where not fitting means the file was cut short.
  Element element(std::size_t at, std::size_t end, bool file_level = false) const {
    if (end - at < kTagBytes) {
      if (file_level) {
        throw std::runtime_error(file_ + ": truncated: the file ends " + std::to_string(end - at) +
                                 " bytes into the tag of the data element at byte " + std::to_string(at));
      }
      fail(at, "expected a data element's 8-byte tag, got " + std::to_string(end - at) + " bytes");
    }
    Element e;
    e.at = at;
    const std::uint32_t first = u32(at);
    if ((first >> 16) != 0) {  // small element: the data is inside the tag
      e.type = first & 0xffff;
      e.size = first >> 16;
      if (e.size > 4) fail(at, "expected a small data element of at most 4 bytes, got " + std::to_string(e.size));
      e.data = at + 4;
      e.next = at + kTagBytes;
      return e;
    }
    e.type = first;
    e.size = u32(at + 4);
    e.data = at + kTagBytes;
    const std::size_t padded = e.type == kMiCompressed ? e.size : (e.size + 7) / 8 * 8;
    if (file_level && padded > end - e.data) {
      throw std::runtime_error(file_ + ": truncated: the data element at byte " + std::to_string(at) + " needs " +
                               std::to_string(padded + kTagBytes) + " bytes, the file ends after " +
                               std::to_string(end - at));
    }
    if (e.size > end - e.data) {
      fail(at, "a data element of " + std::to_string(e.size) + " bytes, but its container ends after " +
                   std::to_string(end - e.data));
    }
    e.next = padded > end - e.data ? end : e.data + padded;
    return e;
  }

  /// Checks the array whose miMATRIX element is `m` (its sub-elements lie in its data), and those inside it.
  void matrix(const Element& m, int depth) const {
    if (m.type != kMiMatrix)
      fail(m.at, "expected an array (miMATRIX, type 14), got data type " + std::to_string(m.type));
    if (depth > kMaxDepth) fail(m.at, "arrays nested more than " + std::to_string(kMaxDepth) + " deep");
    const std::size_t end = m.data + m.size;
    if (m.size == 0) return;  // an empty array: no header, nothing allocated
    const Element flags = element(m.data, end);
    if (flags.type != kMiUint32 || flags.size != 8) fail(flags.at, "expected the array flags (miUINT32, 8 bytes)");
    const std::uint32_t flag_word = u32(flags.data);
    const std::uint32_t array_class = flag_word & 0xff;
    const std::uint64_t nzmax = u32(flags.data + 4);
    const Element dims = element(flags.next, end);
    if (dims.type != kMiInt32 || dims.size % 4 != 0 || dims.size / 4 < 2 || dims.size / 4 > kMaxRank) {
      fail(dims.at, "expected the dimensions (miINT32, 2 to " + std::to_string(kMaxRank) + " of them)");
    }
    // The element count, saturated: anything above the bytes of the file cannot be backed by its data.
    constexpr std::uint64_t kTooMany = std::uint64_t{1} << 62;
    std::uint64_t count = 1;
    for (std::size_t i = 0; i < dims.size / 4; ++i) {
      const auto d = static_cast<std::int32_t>(u32(dims.data + 4 * i));
      if (d < 0) fail(dims.at, "expected dimensions >= 0, got " + std::to_string(d));
      count = count == 0 || d == 0 ? 0 : (count > kTooMany / static_cast<std::uint64_t>(d) ? kTooMany : count * d);
    }
    const Element name = element(dims.next, end);
    if (value_bytes(name.type) != 1) fail(name.at, "expected the array name (miINT8)");
    std::size_t at = name.next;
    const auto claims = [&](std::uint64_t n, const char* what) {
      return "an array of " + std::to_string(count) + " elements (" + std::to_string(n) + " " + what + ")";
    };
    if (array_class == kCellClass || array_class == kStructClass || array_class == kObjectClass) {
      std::uint64_t fields = 1;
      if (array_class == kObjectClass) {
        const Element class_name = element(at, end);
        at = class_name.next;
      }
      if (array_class != kCellClass) {
        const Element length = element(at, end);
        if (length.type != kMiInt32 || length.size != 4) fail(length.at, "expected the field name length (miINT32)");
        const std::uint32_t name_length = u32(length.data);
        const Element names = element(length.next, end);
        if (value_bytes(names.type) != 1 || name_length == 0 || names.size % name_length != 0) {
          fail(names.at, "expected the field names (miINT8, a multiple of the field name length " +
                             std::to_string(name_length) + " bytes)");
        }
        fields = names.size / name_length;
        at = names.next;
      }
      const std::uint64_t arrays = count >= kTooMany / (fields == 0 ? 1 : fields) ? kTooMany : count * fields;
      if (arrays > (end - at) / kTagBytes) {
        fail(m.at,
             claims(arrays, "sub-arrays of at least 8 bytes each") + " in " + std::to_string(end - at) + " bytes");
      }
      for (std::uint64_t i = 0; i < arrays; ++i) {
        const Element sub = element(at, end);
        matrix(sub, depth + 1);
        at = sub.next;
      }
      return;
    }
    if (array_class == kSparseClass) {
      const Element rows = element(at, end);
      const Element columns = element(rows.next, end);
      const std::uint64_t ncols = static_cast<std::uint32_t>(u32(dims.data + 4));
      if (rows.type != kMiInt32 || nzmax > rows.size / 4) {
        fail(rows.at, "expected the row indices of a sparse array (miINT32, nzmax " + std::to_string(nzmax) + ")");
      }
      if (columns.type != kMiInt32 || ncols + 1 > columns.size / 4) {
        fail(columns.at, "expected the column offsets of a sparse array (miINT32, " + std::to_string(ncols + 1) + ")");
      }
      return;  // the values: nnz <= nzmax of them, each read with its own length
    }
    if (array_class == kCharClass || (array_class >= 6 && array_class <= kUint64Class)) {
      for (int part = 0; part < ((flag_word & kComplexFlag) != 0 ? 2 : 1); ++part) {
        if (count == 0 && at >= end) return;
        const Element values = element(at, end);
        const std::size_t size = value_bytes(values.type);
        if (size == 0) fail(values.at, "expected numeric data, got data type " + std::to_string(values.type));
        if (count > values.size / size) {
          fail(values.at, claims(count, part == 0 ? "values" : "imaginary values") + " stored in " +
                              std::to_string(values.size) + " bytes of " + std::to_string(size) + "-byte values");
        }
        at = values.next;
      }
      return;
    }
    fail(flags.at,
         "expected an array class a LASA file holds (cell, struct, numeric, char, logical, sparse), got "
         "class " +
             std::to_string(array_class));
  }

  std::string_view bytes() const { return b_; }

 private:
  std::string_view b_;
  bool little_;
  std::string file_, where_;
};

/// Inflates one compressed variable, adding its size to `inflated` (all variables together stay within the bound).
std::string inflate_variable(const Walker& file, const Element& e, std::size_t& inflated, std::size_t max) {
  z_stream z{};
  if (inflateInit(&z) != Z_OK) file.fail(e.at, "cannot start zlib");
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(file.bytes().data() + e.data));
  z.avail_in = static_cast<uInt>(e.size);
  std::string out;
  int status = Z_OK;
  while (status == Z_OK) {
    const std::size_t chunk = 1 << 16;
    if (inflated + out.size() > max) {
      inflateEnd(&z);
      file.fail(e.at, "compressed variables that inflate to more than " + std::to_string(max) + " bytes in all");
    }
    const std::size_t before = out.size();
    out.resize(before + chunk);
    z.next_out = reinterpret_cast<Bytef*>(out.data() + before);
    z.avail_out = static_cast<uInt>(chunk);
    status = inflate(&z, Z_NO_FLUSH);
    out.resize(before + chunk - z.avail_out);
    if (status == Z_BUF_ERROR && z.avail_in == 0) break;  // the stream stops short: what came out is checked
  }
  inflateEnd(&z);
  if (status != Z_STREAM_END && status != Z_BUF_ERROR) {
    file.fail(e.at, std::string("expected zlib data in a compressed variable: ") + (z.msg != nullptr ? z.msg : "?"));
  }
  if (inflated + out.size() > max) {
    file.fail(e.at, "compressed variables that inflate to more than " + std::to_string(max) + " bytes in all");
  }
  inflated += out.size();
  return out;
}

}  // namespace

void check_mat5_bounds(std::string_view bytes, bool little_endian, const std::string& file, std::size_t max_inflated) {
  constexpr std::size_t kHeaderBytes = 128;
  if (bytes.size() < kHeaderBytes) throw std::runtime_error(file + ": expected a 128-byte MAT file header");
  const Walker top(bytes, little_endian, file, file + ": the data element at byte ");
  std::size_t inflated = 0;
  for (std::size_t at = kHeaderBytes; at < bytes.size();) {
    const Element e = top.element(at, bytes.size(), true);
    if (e.type == kMiCompressed) {
      const std::string data = inflate_variable(top, e, inflated, max_inflated);
      const Walker inner(data, little_endian, file,
                         file + ": the compressed variable at byte " + std::to_string(e.at) + ", inflated byte ");
      for (std::size_t i = 0; i < data.size();) {
        const Element sub = inner.element(i, data.size());
        inner.matrix(sub, 0);
        i = sub.next;
      }
    } else if (e.type == kMiMatrix) {
      top.matrix(e, 0);
    }
    at = e.next;
  }
}

}  // namespace pma
