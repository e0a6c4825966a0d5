// The PNG encoder: chunk layout, CRCs and pixels decoded back with zlib.
#include <gtest/gtest.h>
#include <zlib.h>

#include <fstream>
#include <iterator>

#include "debias/map/topdown.hpp"
#include "test_tmpdir.hpp"

using namespace debias;

namespace {

std::uint32_t be32(const std::vector<std::uint8_t>& v, std::size_t at) {
  return (std::uint32_t{v[at]} << 24U) | (std::uint32_t{v[at + 1]} << 16U) | (std::uint32_t{v[at + 2]} << 8U) |
         v[at + 3];
}

std::vector<std::uint8_t> slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

TEST(MapPng, DecodesBackToTheSamePixels) {
  TempDir tmp;
  map::RgbImage img(37, 11, 7);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      img.set(x, y, static_cast<std::uint8_t>(x * 7), static_cast<std::uint8_t>(y * 20),
              static_cast<std::uint8_t>(x + y));
  img.set(-1, 0, 1, 2, 3);  // outside: ignored
  const auto path = tmp.path() / "a.png";
  map::write_png(path, img);
  const auto f = slurp(path);
  ASSERT_GT(f.size(), 8u + 25u + 12u + 12u);
  const std::vector<std::uint8_t> sig{0x89, 'P', 'N', 'G', '\r', '\n', 0x1A, '\n'};
  EXPECT_TRUE(std::equal(sig.begin(), sig.end(), f.begin()));
  std::vector<std::uint8_t> idat;
  std::size_t at = 8;
  int chunks = 0;
  while (at + 12 <= f.size()) {
    const std::uint32_t len = be32(f, at);
    const std::string type(f.begin() + static_cast<std::ptrdiff_t>(at + 4),
                           f.begin() + static_cast<std::ptrdiff_t>(at + 8));
    const uLong crc = crc32(0L, f.data() + at + 4, len + 4);
    EXPECT_EQ(be32(f, at + 8 + len), static_cast<std::uint32_t>(crc)) << type;
    if (type == "IHDR") {
      EXPECT_EQ(be32(f, at + 8), 37u);
      EXPECT_EQ(be32(f, at + 12), 11u);
    }
    if (type == "IDAT")
      idat.insert(idat.end(), f.begin() + static_cast<std::ptrdiff_t>(at + 8),
                  f.begin() + static_cast<std::ptrdiff_t>(at + 8 + len));
    at += 12 + len;
    ++chunks;
  }
  EXPECT_EQ(chunks, 3);
  EXPECT_EQ(at, f.size());
  std::vector<std::uint8_t> raw(11 * (1 + 37 * 3));
  uLongf n = raw.size();
  ASSERT_EQ(uncompress(raw.data(), &n, idat.data(), static_cast<uLong>(idat.size())), Z_OK);
  ASSERT_EQ(n, raw.size());
  for (int y = 0; y < 11; ++y) {
    EXPECT_EQ(raw[static_cast<std::size_t>(y) * (1 + 37 * 3)], 0);  // filter: none
    for (int x = 0; x < 37; ++x) {
      const std::size_t i = static_cast<std::size_t>(y) * (1 + 37 * 3) + 1 + static_cast<std::size_t>(x) * 3;
      ASSERT_EQ(raw[i], static_cast<std::uint8_t>(x * 7));
      ASSERT_EQ(raw[i + 1], static_cast<std::uint8_t>(y * 20));
      ASSERT_EQ(raw[i + 2], static_cast<std::uint8_t>(x + y));
    }
  }
}

TEST(MapPng, HeightColourRunsFromBlueToRed) {
  std::uint8_t r, g, b;
  map::height_colour(0.0, r, g, b);
  EXPECT_GT(b, r);
  map::height_colour(1.0, r, g, b);
  EXPECT_GT(r, b);
  map::height_colour(std::nan(""), r, g, b);  // no crash, lowest colour
  EXPECT_GT(b, r);
}
