#pragma once
/// 8-bit RGB images written as PNG (libpng), atomically like every other output.
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace saunter {

struct Rgb {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb&, const Rgb&) = default;
};

/// A width x height RGB raster; (0, 0) is the top-left pixel.
class RgbImage {
 public:
  /// Throws std::invalid_argument unless 1 <= width, height <= 2^16.
  RgbImage(int width, int height, Rgb fill = {255, 255, 255});
  int width() const { return width_; }
  int height() const { return height_; }
  void set(int x, int y, Rgb c);
  Rgb at(int x, int y) const;
  /// Fills the w x h block whose top-left pixel is (x, y), clipped to the image.
  void fill_block(int x, int y, int w, int h, Rgb c);
  /// Row-major, 3 bytes per pixel.
  const std::vector<std::uint8_t>& bytes() const { return rgb_; }

 private:
  int width_, height_;
  std::vector<std::uint8_t> rgb_;
};

/// Key/value pairs stored as PNG tEXt chunks (e.g. the axes of a basin map).
using PngText = std::vector<std::pair<std::string, std::string>>;

/// The image as PNG file contents. Throws std::runtime_error if libpng fails.
std::string encode_png(const RgbImage& img, const PngText& text = {});
/// Writes the image to `path` atomically (temporary file, then rename). Throws
/// IoError if the file cannot be created or written, std::runtime_error on a libpng failure.
void write_png(const std::filesystem::path& path, const RgbImage& img, const PngText& text = {});
/// Reads an 8-bit RGB (or gray/palette/alpha, converted) PNG; throws std::invalid_argument naming
/// the file if it cannot be read or is not a PNG. `text` receives its tEXt chunks if given.
RgbImage read_png(const std::filesystem::path& path, PngText* text = nullptr);

}  // namespace saunter
