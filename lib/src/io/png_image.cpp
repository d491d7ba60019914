#include "saunter/io/png_image.hpp"

#include <png.h>

#include <algorithm>
#include <csetjmp>
#include <cstdio>
#include <stdexcept>

#include "saunter/util/atomic_file.hpp"

namespace saunter {

RgbImage::RgbImage(int width, int height, Rgb fill) : width_(width), height_(height) {
  constexpr int kMax = 1 << 16;
  if (width < 1 || height < 1 || width > kMax || height > kMax)
    throw std::invalid_argument("image size " + std::to_string(width) + " x " + std::to_string(height) +
                                ": each side must be in [1, 65536] pixels");
  rgb_.resize(static_cast<std::size_t>(width) * static_cast<std::size_t>(height) * 3);
  for (std::size_t i = 0; i < rgb_.size(); i += 3) rgb_[i] = fill.r, rgb_[i + 1] = fill.g, rgb_[i + 2] = fill.b;
}

void RgbImage::set(int x, int y, Rgb c) {
  if (x < 0 || y < 0 || x >= width_ || y >= height_) return;
  const std::size_t i = (static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(x)) * 3;
  rgb_[i] = c.r, rgb_[i + 1] = c.g, rgb_[i + 2] = c.b;
}

Rgb RgbImage::at(int x, int y) const {
  if (x < 0 || y < 0 || x >= width_ || y >= height_) throw std::out_of_range("pixel outside the image");
  const std::size_t i = (static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(x)) * 3;
  return {rgb_[i], rgb_[i + 1], rgb_[i + 2]};
}

void RgbImage::fill_block(int x, int y, int w, int h, Rgb c) {
  const int x1 = std::min(width_, x + w), y1 = std::min(height_, y + h);
  for (int yy = std::max(0, y); yy < y1; ++yy)
    for (int xx = std::max(0, x); xx < x1; ++xx) set(xx, yy, c);
}

namespace {

void append_bytes(png_structp png, png_bytep data, png_size_t n) {
  auto* out = static_cast<std::string*>(png_get_io_ptr(png));
  out->append(reinterpret_cast<const char*>(data), n);
}
void no_flush(png_structp) {}

// libpng reports errors by longjmp; between setjmp and the end only plain data lives in this frame.
bool encode(const RgbImage& img, const std::vector<png_text>& text, std::string& out) {
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_write_struct(&png, nullptr);
    return false;
  }
  std::vector<png_bytep> rows(static_cast<std::size_t>(img.height()));
  auto* base = const_cast<png_bytep>(img.bytes().data());
  for (int y = 0; y < img.height(); ++y) rows[static_cast<std::size_t>(y)] = base + static_cast<std::size_t>(y) * static_cast<std::size_t>(img.width()) * 3;
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    return false;
  }
  png_set_write_fn(png, &out, append_bytes, no_flush);
  png_set_IHDR(png, info, static_cast<png_uint_32>(img.width()), static_cast<png_uint_32>(img.height()), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT, PNG_FILTER_TYPE_DEFAULT);
  if (!text.empty()) png_set_text(png, info, const_cast<png_textp>(text.data()), static_cast<int>(text.size()));
  png_set_rows(png, info, rows.data());
  png_write_png(png, info, PNG_TRANSFORM_IDENTITY, nullptr);
  png_destroy_write_struct(&png, &info);
  return true;
}

struct ReadBuffer {
  const std::string* data;
  std::size_t pos;
};

void read_bytes(png_structp png, png_bytep data, png_size_t n) {
  auto* in = static_cast<ReadBuffer*>(png_get_io_ptr(png));
  if (in->pos + n > in->data->size()) png_error(png, "truncated PNG");
  std::copy_n(in->data->data() + in->pos, n, reinterpret_cast<char*>(data));
  in->pos += n;
}

bool decode(const std::string& bytes, std::vector<std::uint8_t>& rgb, png_uint_32& w, png_uint_32& h, PngText* text) {
  png_structp png = png_create_read_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  if (!png) return false;
  png_infop info = png_create_info_struct(png);
  if (!info) {
    png_destroy_read_struct(&png, nullptr, nullptr);
    return false;
  }
  ReadBuffer in{&bytes, 0};
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_read_struct(&png, &info, nullptr);
    return false;
  }
  png_set_read_fn(png, &in, read_bytes);
  png_read_png(png, info, PNG_TRANSFORM_STRIP_16 | PNG_TRANSFORM_PACKING | PNG_TRANSFORM_EXPAND | PNG_TRANSFORM_STRIP_ALPHA,
               nullptr);
  w = png_get_image_width(png, info);
  h = png_get_image_height(png, info);
  const int channels = png_get_channels(png, info);
  png_bytepp rows = png_get_rows(png, info);
  rgb.assign(static_cast<std::size_t>(w) * h * 3, 0);
  for (png_uint_32 y = 0; y < h; ++y)
    for (png_uint_32 x = 0; x < w; ++x)
      for (int c = 0; c < 3; ++c)
        rgb[(static_cast<std::size_t>(y) * w + x) * 3 + static_cast<std::size_t>(c)] =
            rows[y][static_cast<std::size_t>(x) * static_cast<std::size_t>(channels) + static_cast<std::size_t>(channels >= 3 ? c : 0)];
  if (text) {
    png_textp t = nullptr;
    int n = 0;
    png_get_text(png, info, &t, &n);
    for (int i = 0; i < n; ++i) text->emplace_back(t[i].key, t[i].text ? t[i].text : "");
  }
  png_destroy_read_struct(&png, &info, nullptr);
  return true;
}

}  // namespace

std::string encode_png(const RgbImage& img, const PngText& text) {
  std::vector<png_text> chunks;
  for (const auto& [k, v] : text) {
    png_text t{};
    t.compression = PNG_TEXT_COMPRESSION_NONE;
    t.key = const_cast<char*>(k.c_str());
    t.text = const_cast<char*>(v.c_str());
    t.text_length = v.size();
    chunks.push_back(t);
  }
  std::string out;
  if (!encode(img, chunks, out)) throw std::runtime_error("PNG encoding failed (libpng)");
  return out;
}

void write_png(const std::filesystem::path& path, const RgbImage& img, const PngText& text) {
  const std::string bytes = encode_png(img, text);
  AtomicFile f(path);
  f.stream().write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  f.commit();
}

RgbImage read_png(const std::filesystem::path& path, PngText* text) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw std::invalid_argument("PNG file " + path.string() + ": cannot be read");
  std::string bytes;
  char buf[65536];
  for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) bytes.append(buf, n);
  std::fclose(f);
  if (bytes.size() < 8 || png_sig_cmp(reinterpret_cast<png_const_bytep>(bytes.data()), 0, 8) != 0)
    throw std::invalid_argument("PNG file " + path.string() + ": not a PNG");
  std::vector<std::uint8_t> rgb;
  png_uint_32 w = 0, h = 0;
  if (!decode(bytes, rgb, w, h, text)) throw std::invalid_argument("PNG file " + path.string() + ": cannot be decoded");
  RgbImage img(static_cast<int>(w), static_cast<int>(h));
  for (png_uint_32 y = 0; y < h; ++y)
    for (png_uint_32 x = 0; x < w; ++x) {
      const std::size_t i = (static_cast<std::size_t>(y) * w + x) * 3;
      img.set(static_cast<int>(x), static_cast<int>(y), {rgb[i], rgb[i + 1], rgb[i + 2]});
    }
  return img;
}

}  // namespace saunter
