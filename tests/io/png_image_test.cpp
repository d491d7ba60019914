// PNG images: encoding round trip through libpng, text chunks, atomic writing, bad input.
#include "saunter/io/png_image.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "saunter/util/io_error.hpp"

namespace saunter {
namespace {

namespace fs = std::filesystem;

fs::path temp_path(const std::string& name) {
  return fs::temp_directory_path() / ("saunter_png_test_" + std::to_string(::getpid()) + "_" + name);
}

TEST(PngImage, RoundTripsPixelsAndText) {
  RgbImage img(7, 3, {1, 2, 3});
  img.set(0, 0, {255, 0, 0});
  img.set(6, 2, {0, 0, 255});
  img.fill_block(2, 1, 2, 5, {10, 20, 30});  // clipped at the bottom
  const fs::path p = temp_path("rt.png");
  write_png(p, img, {{"saunter-basin", "{\"axes\": 2}"}});
  PngText text;
  const RgbImage back = read_png(p, &text);
  fs::remove(p);
  ASSERT_EQ(back.width(), 7);
  ASSERT_EQ(back.height(), 3);
  EXPECT_EQ(back.bytes(), img.bytes());
  EXPECT_EQ(back.at(0, 0), (Rgb{255, 0, 0}));
  EXPECT_EQ(back.at(3, 2), (Rgb{10, 20, 30}));
  EXPECT_EQ(back.at(3, 0), (Rgb{1, 2, 3}));
  ASSERT_EQ(text.size(), 1u);
  EXPECT_EQ(text[0].first, "saunter-basin");
  EXPECT_EQ(text[0].second, "{\"axes\": 2}");
}

TEST(PngImage, EncodedBytesStartWithThePngSignatureAndHeader) {
  const std::string b = encode_png(RgbImage(300, 2));
  ASSERT_GT(b.size(), 24u);
  EXPECT_EQ(b.substr(1, 3), "PNG");
  EXPECT_EQ(b.substr(12, 4), "IHDR");
  const auto be32 = [&](std::size_t o) {
    return (static_cast<unsigned>(static_cast<unsigned char>(b[o])) << 24) |
           (static_cast<unsigned>(static_cast<unsigned char>(b[o + 1])) << 16) |
           (static_cast<unsigned>(static_cast<unsigned char>(b[o + 2])) << 8) | static_cast<unsigned char>(b[o + 3]);
  };
  EXPECT_EQ(be32(16), 300u);
  EXPECT_EQ(be32(20), 2u);
}

TEST(PngImage, BadInputThrowsNamingIt) {
  EXPECT_THROW(RgbImage(0, 5), std::invalid_argument);
  EXPECT_THROW(RgbImage(5, 70000), std::invalid_argument);
  const fs::path p = temp_path("not.png");
  { std::ofstream(p) << "not a png at all"; }
  try {
    read_png(p);
    ADD_FAILURE() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("not a PNG"), std::string::npos) << e.what();
  }
  fs::remove(p);
  EXPECT_THROW(write_png("/dev/null/x.png", RgbImage(2, 2)), IoError);
}

}  // namespace
}  // namespace saunter
