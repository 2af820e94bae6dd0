// Image files: PNG, JPEG and BMP decoded by stb_image into RGB `victor::Image`s, and PNG encoding by
// stb_image_write. Grey, grey+alpha and RGBA become RGB as Pillow's `.convert("RGB")` does (alpha dropped).
#pragma once

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include <stb/stb_image.h>
#include <stb/stb_image_write.h>

#include "victor/error.hpp"
#include "victor/image.hpp"

namespace victor::io {

struct ImageLimits {
  // Refuse images whose header promises more pixels than this, before stb allocates anything.
  std::int64_t max_pixels = std::int64_t(1) << 26;
};

enum class ImageFormat { png, jpeg, bmp, unknown };

// The format from the file's signature. Only these three are accepted: stb_image also guesses formats without
// a signature (TGA), which would turn garbage into an "image".
inline ImageFormat sniff_format(std::span<const std::uint8_t> b) {
  static constexpr std::uint8_t png[] = {0x89, 'P', 'N', 'G', 0x0D, 0x0A, 0x1A, 0x0A};
  if (b.size() >= 8 && std::equal(std::begin(png), std::end(png), b.begin())) return ImageFormat::png;
  if (b.size() >= 3 && b[0] == 0xFF && b[1] == 0xD8 && b[2] == 0xFF) return ImageFormat::jpeg;
  if (b.size() >= 2 && b[0] == 'B' && b[1] == 'M') return ImageFormat::bmp;
  return ImageFormat::unknown;
}

namespace detail {

// A JPEG whose last scan (SOS, FF DA) is not followed by an end-of-image marker (FF D9) is truncated; stb would
// silently decode the missing part as grey, where Pillow raises. Entropy-coded data cannot contain FF D9
// (FF is byte-stuffed), and an embedded thumbnail's markers come before the main image's last scan.
inline bool jpeg_is_complete(std::span<const std::uint8_t> b) {
  std::ptrdiff_t last_sos = -1, last_eoi = -1;
  for (std::size_t i = 0; i + 1 < b.size(); ++i) {
    if (b[i] != 0xFF) continue;
    if (b[i + 1] == 0xDA) last_sos = std::ptrdiff_t(i);
    if (b[i + 1] == 0xD9) last_eoi = std::ptrdiff_t(i);
  }
  return last_sos >= 0 && last_eoi > last_sos;
}

// stb ignores what follows the image data, so a PNG cut inside its last chunk would still decode; a complete PNG
// holds the IEND chunk, whose bytes (length 0, type, CRC) are fixed.
inline bool png_is_complete(std::span<const std::uint8_t> b) {
  static constexpr std::uint8_t iend[] = {0, 0, 0, 0, 'I', 'E', 'N', 'D', 0xAE, 0x42, 0x60, 0x82};
  return std::search(b.begin(), b.end(), std::begin(iend), std::end(iend)) != b.end();
}

inline std::uint32_t le32(std::span<const std::uint8_t> b, std::size_t at) {
  return std::uint32_t(b[at]) | std::uint32_t(b[at + 1]) << 8 | std::uint32_t(b[at + 2]) << 16 | std::uint32_t(b[at + 3]) << 24;
}

// stb reads missing BMP pixels as zeros; an uncompressed BMP must hold every (4-byte padded) row it declares.
inline bool bmp_is_complete(std::span<const std::uint8_t> b) {
  if (b.size() < 30) return false;
  const std::uint32_t info_size = le32(b, 14);
  if (info_size < 40 || b.size() < 34) return true;  // OS/2 headers: left to stb
  const auto width = std::int64_t(std::int32_t(le32(b, 18)));
  const auto height = std::int64_t(std::int32_t(le32(b, 22)));
  const std::int64_t bpp = std::uint16_t(b[28] | b[29] << 8);
  const std::uint32_t compression = le32(b, 30);
  if (compression != 0 && compression != 3) return true;  // run-length encoded: no fixed size
  const std::int64_t row = (std::abs(width) * bpp + 31) / 32 * 4;
  return std::int64_t(le32(b, 10)) + row * std::abs(height) <= std::int64_t(b.size());
}

inline std::vector<std::uint8_t> read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw io_error("image '" + path.string() + "': cannot open: " + std::strerror(errno));
  std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw io_error("image '" + path.string() + "': read failed");
  return bytes;
}

}  // namespace detail

// Decodes an in-memory PNG, JPEG or BMP into packed RGB; `label` names the input in errors.
inline Image decode_image(std::span<const std::uint8_t> bytes, const std::string& label = "<memory>",
                          ImageLimits limits = {}) {
  const std::string where = "image '" + label + "': ";
  const ImageFormat format = sniff_format(bytes);
  if (format == ImageFormat::unknown) throw format_error(where + "not a PNG, JPEG or BMP file (unknown signature)");
  if (bytes.size() > std::size_t(INT32_MAX)) throw format_error(where + "file larger than 2 GB");
  if (format == ImageFormat::jpeg && !detail::jpeg_is_complete(bytes))
    throw format_error(where + "JPEG is truncated (no end-of-image marker after the last scan)");
  if (format == ImageFormat::png && !detail::png_is_complete(bytes))
    throw format_error(where + "PNG is truncated (no IEND chunk)");
  if (format == ImageFormat::bmp && !detail::bmp_is_complete(bytes))
    throw format_error(where + "BMP is truncated (fewer pixel bytes than its header declares)");
  int w = 0, h = 0, c = 0;
  const auto* data = reinterpret_cast<const stbi_uc*>(bytes.data());
  const int n = int(bytes.size());
  if (!stbi_info_from_memory(data, n, &w, &h, &c))
    throw format_error(where + "unreadable header: " + stbi_failure_reason());
  if (std::int64_t(w) * h > limits.max_pixels)
    throw format_error(where + std::to_string(w) + "x" + std::to_string(h) + " exceeds the limit of " +
                       std::to_string(limits.max_pixels) + " pixels");
  std::unique_ptr<stbi_uc, void (*)(void*)> pixels(stbi_load_from_memory(data, n, &w, &h, &c, 3), stbi_image_free);
  if (!pixels) throw format_error(where + "cannot decode: " + stbi_failure_reason());
  Image out(w, h, 3);
  std::memcpy(out.pixels.data(), pixels.get(), out.pixels.size());
  return out;
}

inline Image load_image(const std::filesystem::path& path, ImageLimits limits = {}) {
  const auto bytes = detail::read_file(path);
  return decode_image(bytes, path.string(), limits);
}

// PNG bytes for an 8-bit image of 1 to 4 channels (any row stride).
inline std::vector<std::uint8_t> encode_png(const ImageView& image) {
  if (image.empty() || image.channels < 1 || image.channels > 4)
    throw shape_error("encode_png: need a non-empty image with 1 to 4 channels, got " + std::to_string(image.width) +
                      "x" + std::to_string(image.height) + "x" + std::to_string(image.channels));
  std::vector<std::uint8_t> out;
  auto sink = [](void* context, void* data, int size) {
    auto* v = static_cast<std::vector<std::uint8_t>*>(context);
    v->insert(v->end(), static_cast<std::uint8_t*>(data), static_cast<std::uint8_t*>(data) + size);
  };
  if (!stbi_write_png_to_func(sink, &out, image.width, image.height, image.channels, image.data,
                              int(image.row_stride())))
    throw io_error("encode_png: stb_image_write failed");
  return out;
}

inline void save_png(const std::filesystem::path& path, const ImageView& image) {
  const auto bytes = encode_png(image);
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), std::streamsize(bytes.size()));
  if (!out) throw io_error("image '" + path.string() + "': cannot write");
}

}  // namespace victor::io
