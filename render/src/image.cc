#include "shapetrack/render/image.h"

#include <zlib.h>

#include <cstdlib>

// The PNGs' deflate: zlib's (level 6) instead of stb's own, which was a fifth to a quarter of
// report.html's cost (issue 28, item 9); stb hands it the filtered rows and frees the result.
namespace {
unsigned char* ShapetrackPngDeflate(unsigned char* data, int data_len, int* out_len, int /*stb_quality*/) {
  uLongf n = compressBound(static_cast<uLong>(data_len));
  auto* out = static_cast<unsigned char*>(std::malloc(n));
  if (!out) return nullptr;
  if (compress2(out, &n, data, static_cast<uLong>(data_len), 6) != Z_OK) {
    std::free(out);
    return nullptr;
  }
  *out_len = static_cast<int>(n);
  return out;
}
}  // namespace
#define STBIW_ZLIB_COMPRESS ShapetrackPngDeflate
#define STB_IMAGE_WRITE_IMPLEMENTATION
#define STB_TRUETYPE_IMPLEMENTATION
#define STB_RECT_PACK_IMPLEMENTATION
#include <stb_rect_pack.h>
#include <stb_image_write.h>
#include <stb_truetype.h>

#include <stdexcept>

#include "shapetrack/io/files.h"

namespace shapetrack::render {

namespace {
void AppendBytes(void* context, void* data, int size) {
  static_cast<std::string*>(context)->append(static_cast<const char*>(data), static_cast<std::size_t>(size));
}
}  // namespace

std::string EncodePng(const Image& image) {
  if (image.width <= 0 || image.height <= 0 ||
      image.rgb.size() != static_cast<std::size_t>(image.width) * image.height * 3)
    throw std::runtime_error("EncodePng: image size does not match its pixel buffer");
  std::string out;
  if (!stbi_write_png_to_func(&AppendBytes, &out, image.width, image.height, 3, image.rgb.data(), image.width * 3))
    throw std::runtime_error("EncodePng: stb_image_write failed");
  return out;
}

void WritePng(const Image& image, const std::string& path) { io::WriteFileAtomic(path, EncodePng(image)); }

std::string Base64(const std::string& bytes) {
  static const char* kTable = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += kTable[(v >> 18) & 63];
    out += kTable[(v >> 12) & 63];
    out += kTable[(v >> 6) & 63];
    out += kTable[v & 63];
  }
  if (i + 1 == bytes.size()) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    out += kTable[(v >> 18) & 63];
    out += kTable[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == bytes.size()) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) | (static_cast<unsigned char>(bytes[i + 1]) << 8);
    out += kTable[(v >> 18) & 63];
    out += kTable[(v >> 12) & 63];
    out += kTable[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

}  // namespace shapetrack::render
