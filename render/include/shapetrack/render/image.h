// RGB images as the canvas reads them back, and their PNG encoding (stb_image_write).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace shapetrack::render {

/// 8-bit RGB image, row 0 at the top, 3 bytes per pixel, no row padding.
struct Image {
  int width = 0;
  int height = 0;
  std::vector<std::uint8_t> rgb;

  const std::uint8_t* Pixel(int x, int y) const { return &rgb[(static_cast<std::size_t>(y) * width + x) * 3]; }
};

/// PNG file contents of `image`. Throws std::runtime_error if encoding fails.
std::string EncodePng(const Image& image);

/// Writes `image` as PNG via a temporary file + rename.
void WritePng(const Image& image, const std::string& path);

/// RFC 4648 base64, for embedding images in HTML as data: URIs.
std::string Base64(const std::string& bytes);

}  // namespace shapetrack::render
