// safetensors: a reader exact to the format's rules (memory-mapped, F32/F16/BF16 read as fp32) and a
// canonical writer for checkpoints. Format: u64 LE header size N, N bytes of JSON, then the data section.
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "victor/error.hpp"
#include "victor/tensor.hpp"
#include "victor/utf8.hpp"

namespace victor::safetensors {

static_assert(std::endian::native == std::endian::little, "safetensors data is little-endian; add byte swapping");

// The format's limit on the JSON header (the reference implementation's MAX_HEADER_SIZE).
inline constexpr std::uint64_t max_header_size = 100'000'000;

// Every dtype the format defines; only F32, F16 and BF16 are read into fp32, the rest are listed but skippable
// (e.g. HF's int64 `position_ids`).
enum class Dtype { BOOL, U8, I8, F8_E5M2, F8_E4M3, I16, U16, F16, BF16, I32, U32, F32, F64, I64, U64 };

struct DtypeName {
  Dtype dtype;
  std::string_view name;
  std::size_t bytes;
};

inline constexpr DtypeName dtype_table[] = {
    {Dtype::BOOL, "BOOL", 1}, {Dtype::U8, "U8", 1},   {Dtype::I8, "I8", 1},     {Dtype::F8_E5M2, "F8_E5M2", 1},
    {Dtype::F8_E4M3, "F8_E4M3", 1}, {Dtype::I16, "I16", 2}, {Dtype::U16, "U16", 2}, {Dtype::F16, "F16", 2},
    {Dtype::BF16, "BF16", 2}, {Dtype::I32, "I32", 4}, {Dtype::U32, "U32", 4}, {Dtype::F32, "F32", 4},
    {Dtype::F64, "F64", 8},   {Dtype::I64, "I64", 8}, {Dtype::U64, "U64", 8}};

inline std::string_view dtype_name(Dtype d) {
  for (const auto& e : dtype_table)
    if (e.dtype == d) return e.name;
  return "?";
}
inline std::size_t dtype_size(Dtype d) {
  for (const auto& e : dtype_table)
    if (e.dtype == d) return e.bytes;
  return 0;
}
inline std::optional<Dtype> parse_dtype(std::string_view s) {
  for (const auto& e : dtype_table)
    if (e.name == s) return e.dtype;
  return std::nullopt;
}
inline bool is_float_readable(Dtype d) { return d == Dtype::F32 || d == Dtype::F16 || d == Dtype::BF16; }

// IEEE binary16 <-> binary32, exact in the widening direction, round-to-nearest-even when narrowing.
inline float half_to_float(std::uint16_t h) {
  const std::uint32_t sign = std::uint32_t(h & 0x8000u) << 16;
  std::uint32_t exp = (h >> 10) & 0x1Fu;
  std::uint32_t man = h & 0x3FFu;
  std::uint32_t bits;
  if (exp == 0x1F) {
    bits = sign | 0x7F800000u | (man << 13);
  } else if (exp != 0) {
    bits = sign | ((exp + 112) << 23) | (man << 13);
  } else if (man == 0) {
    bits = sign;
  } else {  // subnormal: normalise the mantissa
    exp = 113;
    while ((man & 0x400u) == 0) {
      man <<= 1;
      --exp;
    }
    bits = sign | (exp << 23) | ((man & 0x3FFu) << 13);
  }
  return std::bit_cast<float>(bits);
}
inline std::uint16_t float_to_half(float f) {
  const std::uint32_t x = std::bit_cast<std::uint32_t>(f);
  const std::uint16_t sign = std::uint16_t((x >> 16) & 0x8000u);
  const std::uint32_t abs = x & 0x7FFFFFFFu;
  if (abs > 0x7F800000u) return sign | 0x7E00u;             // NaN
  if (abs >= 0x477FF000u) return sign | 0x7C00u;            // rounds to >= 65520: infinity
  if (abs < 0x38800000u) {                                  // below the smallest normal half: subnormal
    const float scaled = std::bit_cast<float>(abs) * 16777216.0f;  // * 2^24: units of the smallest subnormal
    return sign | std::uint16_t(std::nearbyint(scaled));
  }
  const std::uint32_t rounded = abs + 0x0FFFu + ((abs >> 13) & 1u);  // nearest-even on the 13 dropped bits
  return sign | std::uint16_t((rounded - 0x38000000u) >> 13);
}
inline float bf16_to_float(std::uint16_t b) { return std::bit_cast<float>(std::uint32_t(b) << 16); }
inline std::uint16_t float_to_bf16(float f) {
  const std::uint32_t x = std::bit_cast<std::uint32_t>(f);
  if ((x & 0x7FFFFFFFu) > 0x7F800000u) return std::uint16_t((x >> 16) | 0x40u);  // keep NaN a NaN
  return std::uint16_t((x + 0x7FFFu + ((x >> 16) & 1u)) >> 16);
}

// One tensor's header entry; `begin`/`end` are offsets into the data section.
struct TensorInfo {
  Dtype dtype{};
  std::vector<std::int64_t> shape;
  std::size_t begin = 0;
  std::size_t end = 0;

  std::size_t numel() const {
    std::size_t n = 1;
    for (auto d : shape) n *= std::size_t(d);
    return n;
  }
};

struct ReadOptions {
  bool allow_non_finite = false;  // a NaN/Inf weight is a broken checkpoint: reject it unless asked not to
};

namespace detail {

// The file's bytes, memory-mapped or owned; shared by copies of a File.
class Storage {
 public:
  explicit Storage(std::vector<std::uint8_t> bytes) : owned_(std::move(bytes)), data_(owned_.data()), size_(owned_.size()) {}
  Storage(const std::uint8_t* mapped, std::size_t size) : data_(mapped), size_(size), mapped_(true) {}
  Storage(const Storage&) = delete;
  Storage& operator=(const Storage&) = delete;
  ~Storage() {
    if (mapped_ && size_ > 0) ::munmap(const_cast<std::uint8_t*>(data_), size_);
  }
  std::span<const std::uint8_t> bytes() const { return {data_, size_}; }

 private:
  std::vector<std::uint8_t> owned_;
  const std::uint8_t* data_;
  std::size_t size_;
  bool mapped_ = false;
};

inline std::shared_ptr<Storage> map_file(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw io_error("safetensors '" + path + "': cannot open: " + std::strerror(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    throw io_error("safetensors '" + path + "': not a regular file");
  }
  const auto size = std::size_t(st.st_size);
  if (size == 0) {
    ::close(fd);
    return std::make_shared<Storage>(std::vector<std::uint8_t>{});
  }
  void* p = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
  ::close(fd);
  if (p == MAP_FAILED) throw io_error("safetensors '" + path + "': cannot map: " + std::strerror(errno));
  return std::make_shared<Storage>(static_cast<const std::uint8_t*>(p), size);
}

inline std::string shape_string(std::span<const std::int64_t> shape) {
  std::string s = "[";
  for (std::size_t i = 0; i < shape.size(); ++i) s += (i ? ", " : "") + std::to_string(shape[i]);
  return s + "]";
}

}  // namespace detail

// A validated safetensors file. Cheap to copy (the bytes are shared); reading is const and thread-safe.
class File {
 public:
  File(std::shared_ptr<const detail::Storage> storage, std::string label, ReadOptions options = {})
      : storage_(std::move(storage)), label_(std::move(label)), options_(options) {
    parse();
  }

  const std::string& label() const { return label_; }

  // Tensor names in sorted order (`__metadata__` is not a tensor).
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    out.reserve(tensors_.size());
    for (const auto& [name, info] : tensors_) out.push_back(name);
    return out;
  }
  std::size_t size() const { return tensors_.size(); }
  bool contains(std::string_view name) const { return tensors_.find(name) != tensors_.end(); }

  const TensorInfo& info(std::string_view name) const {
    const auto it = tensors_.find(name);
    if (it == tensors_.end()) throw format_error(where(name) + "no such tensor");
    return it->second;
  }

  const std::map<std::string, std::string, std::less<>>& metadata() const { return metadata_; }

  // The tensor as a matrix: 2-D as is, 1-D as 1 x n, 0-D as 1 x 1, N-D as shape[0] x (product of the rest)
  // (e.g. a conv weight [out, in, kh, kw] becomes out x in*kh*kw, PyTorch's row-major flattening).
  Matrix read(std::string_view name) const {
    const TensorInfo& t = info(name);
    Index rows = 1, cols = 1;
    if (t.shape.size() == 1) {
      cols = Index(t.shape[0]);
    } else if (t.shape.size() >= 2) {
      rows = Index(t.shape[0]);
      cols = rows == 0 ? 0 : Index(t.numel() / std::size_t(rows));
    }
    Matrix m(rows, cols);
    convert(name, t, {m.data(), std::size_t(m.size())});
    return m;
  }

  // read() that first checks the shape, so a loader's error names the tensor, what it has and what it needs.
  Matrix read(std::string_view name, std::span<const std::int64_t> expected_shape) const {
    check_shape(name, expected_shape);
    return read(name);
  }
  Matrix read(std::string_view name, std::initializer_list<std::int64_t> expected_shape) const {
    return read(name, std::span<const std::int64_t>(expected_shape.begin(), expected_shape.size()));
  }

  // Flat fp32 copy into a caller's buffer (e.g. an Eigen map), whose size must equal the element count.
  void read_into(std::string_view name, std::span<float> out) const {
    const TensorInfo& t = info(name);
    if (out.size() != t.numel())
      throw shape_error(where(name) + "has " + std::to_string(t.numel()) + " elements " +
                        detail::shape_string(t.shape) + ", the destination holds " + std::to_string(out.size()));
    convert(name, t, out);
  }
  void read_into(std::string_view name, std::span<float> out, std::span<const std::int64_t> expected_shape) const {
    check_shape(name, expected_shape);
    read_into(name, out);
  }

  void check_shape(std::string_view name, std::span<const std::int64_t> expected) const {
    const TensorInfo& t = info(name);
    if (!std::ranges::equal(t.shape, expected))
      throw shape_error(where(name) + "has shape " + detail::shape_string(t.shape) + ", expected " +
                        detail::shape_string(expected));
  }

  // The raw little-endian bytes of a tensor of any dtype, for callers that handle other dtypes themselves.
  std::span<const std::uint8_t> bytes(std::string_view name) const {
    const TensorInfo& t = info(name);
    return storage_->bytes().subspan(data_start_ + t.begin, t.end - t.begin);
  }

 private:
  using Index = Eigen::Index;

  std::string where(std::string_view tensor = {}) const {
    std::string s = "safetensors '" + label_ + "': ";
    if (!tensor.empty()) s += "tensor '" + std::string(tensor) + "': ";
    return s;
  }
  [[noreturn]] void fail(std::string_view tensor, const std::string& rule) const {
    throw format_error(where(tensor) + rule);
  }

  void convert(std::string_view name, const TensorInfo& t, std::span<float> out) const {
    if (!is_float_readable(t.dtype))
      fail(name, "dtype " + std::string(dtype_name(t.dtype)) + " cannot be read as fp32 (F32, F16, BF16 only)");
    const std::uint8_t* src = storage_->bytes().data() + data_start_ + t.begin;
    const std::size_t n = out.size();
    // memcpy per element: the data section has no alignment guarantee.
    if (t.dtype == Dtype::F32) {
      std::memcpy(out.data(), src, n * 4);
    } else {
      const bool half = t.dtype == Dtype::F16;
      for (std::size_t i = 0; i < n; ++i) {
        std::uint16_t v;
        std::memcpy(&v, src + 2 * i, 2);
        out[i] = half ? half_to_float(v) : bf16_to_float(v);
      }
    }
    if (!options_.allow_non_finite) {
      const auto bad = std::ranges::find_if(out, [](float v) { return !std::isfinite(v); });
      if (bad != out.end())
        throw shape_error(where(name) + "element " + std::to_string(bad - out.begin()) +
                          " is not finite (" + std::to_string(*bad) + ")");
    }
  }

  void parse() {
    const auto all = storage_->bytes();
    if (all.size() < 8) fail({}, "file is " + std::to_string(all.size()) + " bytes, shorter than the 8-byte header size");
    std::uint64_t n = 0;
    std::memcpy(&n, all.data(), 8);
    if (n > max_header_size)
      fail({}, "header size " + std::to_string(n) + " exceeds the limit of " + std::to_string(max_header_size) + " bytes");
    if (n > all.size() - 8)
      fail({}, "header size " + std::to_string(n) + " runs past the end of the file (" + std::to_string(all.size()) +
                   " bytes): truncated");
    if (n < 2 || all[8] != '{') fail({}, "header does not start with '{': not a JSON object");
    const std::string_view text(reinterpret_cast<const char*>(all.data() + 8), std::size_t(n));
    data_start_ = 8 + std::size_t(n);
    const std::size_t data_size = all.size() - data_start_;

    nlohmann::json header;
    // The callback sees each top-level key, so a name given twice is an error, not silently the last one.
    std::vector<std::string> keys;
    auto on_event = [&](int depth, nlohmann::json::parse_event_t event, nlohmann::json& parsed) {
      if (event == nlohmann::json::parse_event_t::key && depth == 1) keys.push_back(parsed.get<std::string>());
      return true;
    };
    try {
      header = nlohmann::json::parse(text.begin(), text.end(), on_event);
    } catch (const nlohmann::json::exception& e) {
      fail({}, std::string("header is not valid JSON: ") + e.what());
    }
    if (!header.is_object()) fail({}, "header is not a JSON object");
    std::ranges::sort(keys);
    if (const auto dup = std::ranges::adjacent_find(keys); dup != keys.end()) fail(*dup, "name appears twice in the header");

    for (const auto& [name, entry] : header.items()) {
      if (name == "__metadata__") {
        parse_metadata(entry);
        continue;
      }
      TensorInfo t = parse_entry(name, entry);
      tensors_.emplace(name, std::move(t));
    }
    // Offsets must tile the data section exactly: sorted by begin, each starts where the previous ended.
    std::vector<std::pair<const std::string*, const TensorInfo*>> order;
    for (const auto& [name, t] : tensors_) order.emplace_back(&name, &t);
    std::ranges::sort(order, [](const auto& a, const auto& b) {
      return std::pair(a.second->begin, a.second->end) < std::pair(b.second->begin, b.second->end);
    });
    std::size_t expected = 0;
    for (const auto& [name, t] : order) {
      if (t->begin != expected)
        fail(*name, "data_offsets begin at " + std::to_string(t->begin) + " but the previous tensor ends at " +
                        std::to_string(expected) + (t->begin < expected ? " (overlap)" : " (gap)"));
      if (t->end > data_size)
        fail(*name, "data_offsets end at " + std::to_string(t->end) + ", past the data section of " +
                        std::to_string(data_size) + " bytes: truncated");
      expected = t->end;
    }
    if (expected != data_size)
      fail({}, "tensors cover " + std::to_string(expected) + " bytes of the " + std::to_string(data_size) +
                   "-byte data section (trailing bytes)");
  }

  TensorInfo parse_entry(const std::string& name, const nlohmann::json& e) const {
    if (!e.is_object()) fail(name, "entry is not an object");
    for (const char* field : {"dtype", "shape", "data_offsets"})
      if (!e.contains(field)) fail(name, std::string("missing field '") + field + "'");
    TensorInfo t;
    if (!e["dtype"].is_string()) fail(name, "dtype is not a string");
    const auto dtype = parse_dtype(e["dtype"].get_ref<const std::string&>());
    if (!dtype) fail(name, "unknown dtype '" + e["dtype"].get<std::string>() + "'");
    t.dtype = *dtype;

    const auto& shape = e["shape"];
    if (!shape.is_array()) fail(name, "shape is not an array");
    std::size_t numel = 1;
    for (const auto& d : shape) {
      if (!d.is_number_unsigned()) fail(name, "shape holds " + d.dump() + ", not a non-negative integer");
      const auto v = d.get<std::uint64_t>();
      if (v > (std::uint64_t(1) << 48) || (v != 0 && numel > (std::uint64_t(1) << 48) / v))
        fail(name, "shape " + shape.dump() + " has too many elements");
      numel *= std::size_t(v);
      t.shape.push_back(std::int64_t(v));
    }
    const auto& off = e["data_offsets"];
    if (!off.is_array() || off.size() != 2 || !off[0].is_number_unsigned() || !off[1].is_number_unsigned())
      fail(name, "data_offsets " + off.dump() + " is not a pair of non-negative integers");
    t.begin = off[0].get<std::size_t>();
    t.end = off[1].get<std::size_t>();
    if (t.end < t.begin) fail(name, "data_offsets " + off.dump() + " end before they begin");
    const std::size_t bytes = numel * dtype_size(t.dtype);
    if (t.end - t.begin != bytes)
      fail(name, "data_offsets " + off.dump() + " span " + std::to_string(t.end - t.begin) + " bytes, but shape " +
                     shape.dump() + " of " + std::string(dtype_name(t.dtype)) + " needs " + std::to_string(bytes));
    return t;
  }

  void parse_metadata(const nlohmann::json& m) {
    if (!m.is_object()) fail("__metadata__", "is not an object of strings");
    for (const auto& [k, v] : m.items()) {
      if (!v.is_string()) fail("__metadata__", "value of '" + k + "' is " + v.dump() + ", not a string");
      metadata_.emplace(k, v.get<std::string>());
    }
  }

  std::shared_ptr<const detail::Storage> storage_;
  std::string label_;
  ReadOptions options_;
  std::size_t data_start_ = 0;
  std::map<std::string, TensorInfo, std::less<>> tensors_;
  std::map<std::string, std::string, std::less<>> metadata_;
};

// Opens and validates a file (memory-mapped; the mapping lives as long as any copy of the File).
inline File open(const std::filesystem::path& path, ReadOptions options = {}) {
  return File(detail::map_file(path.string()), path.string(), options);
}

// Validates an in-memory file; `label` names it in error messages.
inline File from_bytes(std::vector<std::uint8_t> bytes, std::string label = "<memory>", ReadOptions options = {}) {
  return File(std::make_shared<detail::Storage>(std::move(bytes)), std::move(label), options);
}

// Builds a canonical file: tensors in sorted-name order, contiguous, header padded with spaces to a multiple of 8.
class Writer {
 public:
  // Adds a tensor from fp32 values in row-major order, stored as `dtype` (F32, F16 or BF16).
  void add(std::string name, std::span<const float> values, std::vector<std::int64_t> shape, Dtype dtype = Dtype::F32) {
    if (name.empty() || name == "__metadata__") throw schema_error("safetensors writer: invalid tensor name '" + name + "'");
    require_utf8(name, "safetensors writer: tensor name");  // the header is JSON, which holds only UTF-8
    if (!is_float_readable(dtype))
      throw schema_error("safetensors writer: tensor '" + name + "': dtype " + std::string(dtype_name(dtype)) +
                         " is not writable from fp32");
    std::size_t numel = 1;
    for (auto d : shape) {
      if (d < 0) throw shape_error("safetensors writer: tensor '" + name + "': negative dimension in " + detail::shape_string(shape));
      numel *= std::size_t(d);
    }
    if (numel != values.size())
      throw shape_error("safetensors writer: tensor '" + name + "': shape " + detail::shape_string(shape) + " needs " +
                        std::to_string(numel) + " values, got " + std::to_string(values.size()));
    Pending p{dtype, std::move(shape), {}};
    p.bytes.resize(values.size() * dtype_size(dtype));
    for (std::size_t i = 0; i < values.size(); ++i) {
      if (dtype == Dtype::F32) {
        std::memcpy(p.bytes.data() + 4 * i, &values[i], 4);
      } else {
        const std::uint16_t v = dtype == Dtype::F16 ? float_to_half(values[i]) : float_to_bf16(values[i]);
        std::memcpy(p.bytes.data() + 2 * i, &v, 2);
      }
    }
    if (!tensors_.emplace(name, std::move(p)).second)
      throw schema_error("safetensors writer: tensor '" + name + "' added twice");
  }
  // Adds a matrix with shape [rows, cols].
  void add(std::string name, const ConstMatrixRef& m, Dtype dtype = Dtype::F32) {
    const Matrix packed = m;  // a Ref may be strided: pack it row-major
    add(std::move(name), std::span<const float>(packed.data(), std::size_t(packed.size())), {packed.rows(), packed.cols()}, dtype);
  }

  void metadata(std::string key, std::string value) {
    require_utf8(key, "safetensors writer: metadata key");
    require_utf8(value, "safetensors writer: metadata '" + key + "'");
    metadata_[std::move(key)] = std::move(value);
  }

  std::vector<std::uint8_t> to_bytes() const {
    nlohmann::json header = nlohmann::json::object();
    std::size_t offset = 0;
    for (const auto& [name, p] : tensors_) {
      header[name] = {{"dtype", dtype_name(p.dtype)}, {"shape", p.shape}, {"data_offsets", {offset, offset + p.bytes.size()}}};
      offset += p.bytes.size();
    }
    if (!metadata_.empty()) header["__metadata__"] = metadata_;
    std::string text = header.dump();
    text.resize((text.size() + 7) / 8 * 8, ' ');  // 8 + N stays a multiple of 8, so F32 data starts aligned
    std::vector<std::uint8_t> out(8 + text.size());
    const std::uint64_t n = text.size();
    std::memcpy(out.data(), &n, 8);
    std::memcpy(out.data() + 8, text.data(), text.size());
    out.reserve(out.size() + offset);
    for (const auto& [name, p] : tensors_) out.insert(out.end(), p.bytes.begin(), p.bytes.end());
    return out;
  }

  // Writes to a temporary file beside `path` and renames it, so a crash never leaves half a checkpoint.
  void save(const std::filesystem::path& path) const {
    const auto bytes = to_bytes();
    const std::filesystem::path tmp = path.string() + ".tmp";
    std::FILE* f = std::fopen(tmp.c_str(), "wb");
    if (!f) throw io_error("safetensors '" + path.string() + "': cannot write: " + std::strerror(errno));
    const bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
    if (std::fclose(f) != 0 || !ok) {
      std::filesystem::remove(tmp);
      throw io_error("safetensors '" + path.string() + "': write failed");
    }
    std::error_code ec;
    std::filesystem::rename(tmp, path, ec);
    if (ec) throw io_error("safetensors '" + path.string() + "': cannot rename: " + ec.message());
  }

 private:
  struct Pending {
    Dtype dtype;
    std::vector<std::int64_t> shape;
    std::vector<std::uint8_t> bytes;
  };
  std::map<std::string, Pending> tensors_;
  std::map<std::string, std::string> metadata_;
};

}  // namespace victor::safetensors
