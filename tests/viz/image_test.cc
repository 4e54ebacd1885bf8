// Render sizes, output-path checks and the PNG writer (decoded back with zlib).
#include "tdes/viz/image.h"

#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "tdes/core/error.h"

namespace tdes {
namespace {

namespace fs = std::filesystem;

std::uint32_t U32(const std::vector<std::uint8_t>& b, std::size_t at) {
  return std::uint32_t{b[at]} << 24 | std::uint32_t{b[at + 1]} << 16 |
         std::uint32_t{b[at + 2]} << 8 | b[at + 3];
}

TEST(ParseRenderSize, AcceptsWxHAndRefusesTheRest) {
  const RenderSize s = ParseRenderSize("320x240", "--size", true);
  EXPECT_EQ(s.width, 320);
  EXPECT_EQ(s.height, 240);
  EXPECT_EQ(ParseRenderSize("321x1", "--size", false).width, 321);
  for (const char* bad :
       {"0x240", "320x0", "320", "x240", "320x240x", "-2x4", "4097x480", "640x4097", "axb", ""}) {
    EXPECT_THROW(ParseRenderSize(bad, "--size", false), UsageError) << bad;
  }
  EXPECT_THROW(ParseRenderSize("321x240", "--size", true), UsageError);
}

TEST(CheckWritableOutput, RefusesMissingFoldersAndFolders) {
  const fs::path dir = fs::temp_directory_path() / ("tdes_image_test_" + std::to_string(getpid()));
  fs::create_directories(dir);
  EXPECT_NO_THROW(CheckWritableOutput(dir / "a.png"));
  EXPECT_THROW(CheckWritableOutput(dir / "missing" / "a.png"), UsageError);
  EXPECT_THROW(CheckWritableOutput(dir), UsageError);
  fs::remove_all(dir);
}

TEST(WritePng, DecodesBackToTheSamePixels) {
  Image image{5, 3, {}};
  for (int i = 0; i < 5 * 3 * 3; ++i) image.rgb.push_back(static_cast<std::uint8_t>(i * 37 + 11));
  const fs::path path =
      fs::temp_directory_path() / ("tdes_png_" + std::to_string(getpid()) + ".png");
  WritePng(path, image);
  std::ifstream in(path, std::ios::binary);
  const std::vector<std::uint8_t> png{std::istreambuf_iterator<char>(in), {}};
  fs::remove(path);
  ASSERT_GT(png.size(), 8u + 25u + 12u);
  EXPECT_EQ(std::vector<std::uint8_t>(png.begin(), png.begin() + 8),
            (std::vector<std::uint8_t>{0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'}));
  EXPECT_EQ(std::string(png.begin() + 12, png.begin() + 16), "IHDR");
  EXPECT_EQ(U32(png, 16), 5u);
  EXPECT_EQ(U32(png, 20), 3u);
  // IDAT right after IHDR (8 + 4 + 4 + 13 + 4 bytes); every CRC checks out
  std::size_t at = 8;
  std::vector<std::uint8_t> idat;
  while (at + 12 <= png.size()) {
    const std::uint32_t n = U32(png, at);
    const std::string type(png.begin() + at + 4, png.begin() + at + 8);
    EXPECT_EQ(crc32(0L, png.data() + at + 4, n + 4), U32(png, at + 8 + n)) << type;
    if (type == "IDAT") idat.assign(png.begin() + at + 8, png.begin() + at + 8 + n);
    at += 12 + n;
  }
  EXPECT_EQ(at, png.size());
  std::vector<std::uint8_t> raw(3 * (1 + 5 * 3));
  uLongf raw_size = raw.size();
  ASSERT_EQ(uncompress(raw.data(), &raw_size, idat.data(), idat.size()), Z_OK);
  ASSERT_EQ(raw_size, raw.size());
  // undo the Sub filter row by row
  std::vector<std::uint8_t> pixels;
  for (int y = 0; y < 3; ++y) {
    const std::uint8_t* row = raw.data() + y * 16;
    ASSERT_EQ(row[0], 1);
    for (int i = 0; i < 15; ++i) {
      pixels.push_back(
          static_cast<std::uint8_t>(row[1 + i] + (i >= 3 ? pixels[y * 15 + i - 3] : 0)));
    }
  }
  EXPECT_EQ(pixels, image.rgb);
}

}  // namespace
}  // namespace tdes
