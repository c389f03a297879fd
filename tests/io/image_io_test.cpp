#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "engine/core/error.h"
#include "engine/io/image_io.h"
#include "support/files.h"

namespace cellproj {
namespace {

Image gradientImage() {
  Image image(5, 3);
  for (int y = 0; y < 3; ++y)
    for (int x = 0; x < 5; ++x) {
      const float a = 0.2f * float(x);
      image.at(x, y) = {0.5f * a, 0.25f * a * float(y), 0.1f * a, a};  // premultiplied: rgb <= a
    }
  return image;
}

TEST(ImageIo, ExrRoundTripsFloatPremultipliedRgba) {
  const std::string path = ::testing::TempDir() + "image_io_roundtrip.exr";
  const Image image = gradientImage();
  writeImage(path, image, {0.0, 0.0, 0.0});
  const Image back = readImage(path);
  ASSERT_EQ(back.width, 5);
  ASSERT_EQ(back.height, 3);
  for (size_t k = 0; k < image.pixels.size(); ++k)
    for (int c = 0; c < 4; ++c) EXPECT_EQ(back.pixels[k][c], image.pixels[k][c]);
}

TEST(ImageIo, PngIsCompositedOverTheBackgroundInSrgb) {
  const std::string path = ::testing::TempDir() + "image_io_composite.png";
  const Image image = gradientImage();
  const Vec3 background{0.0, 0.5, 1.0};
  writeImage(path, image, background);
  const Image back = readImage(path);
  ASSERT_EQ(back.width, 5);
  for (size_t k = 0; k < image.pixels.size(); ++k)
    for (int c = 0; c < 3; ++c) {
      const double expected = image.pixels[k][c] + (1.0 - image.pixels[k].a) * background[c];
      // 8 bits in sRGB: half a step at most, a step is below 1/255 * 2 in linear.
      EXPECT_NEAR(back.pixels[k][c], expected, 1.0 / 255.0) << k << " " << c;
    }
  // Row 0 is the top: pixel (4, 0) has alpha 0.8 and no green of its own.
  EXPECT_NEAR(back.at(4, 0).g, 0.2 * 0.5, 1.0 / 255.0);
}

TEST(ImageIo, UnknownExtensionIsInputError) {
  try {
    writeImage(::testing::TempDir() + "x.jpg", gradientImage(), {0, 0, 0});
    FAIL();
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("output must end in .exr or .png"), std::string::npos);
  }
}

TEST(ImageIo, BadFilesAreInputErrorsNamingThem) {
  // Not an image, truncated, or not writable: one InputError naming the
  // file, from OpenEXR's exceptions and libpng's messages alike.
  const std::string text = ::testing::TempDir() + "not_an_image";
  std::FILE* f = std::fopen((text + ".exr").c_str(), "w");
  std::fputs("hello", f);
  std::fclose(f);
  f = std::fopen((text + ".png").c_str(), "w");
  std::fputs("hello", f);
  std::fclose(f);
  const std::string written = ::testing::TempDir() + "whole.exr";
  writeImage(written, gradientImage(), {0, 0, 0});
  std::string bytes;
  {
    std::FILE* in = std::fopen(written.c_str(), "rb");
    char buffer[4096];
    size_t n;
    while ((n = std::fread(buffer, 1, sizeof buffer, in)) > 0) bytes.append(buffer, n);
    std::fclose(in);
  }
  const std::string truncated = ::testing::TempDir() + "truncated.exr";
  f = std::fopen(truncated.c_str(), "wb");
  std::fwrite(bytes.data(), 1, bytes.size() / 2, f);
  std::fclose(f);
  for (const std::string& path : {text + ".exr", text + ".png", truncated}) {
    try {
      readImage(path);
      ADD_FAILURE() << path << " was read";
    } catch (const InputError& error) {
      EXPECT_EQ(std::string(error.what()).rfind(path + ": ", 0), 0u) << error.what();
      EXPECT_EQ(std::string(error.what()).find('\n'), std::string::npos) << error.what();
    }
  }
  for (const char* name : {"/nonexistent/dir/x.exr", "/nonexistent/dir/x.png"}) {
    try {
      writeImage(name, gradientImage(), {0, 0, 0});
      ADD_FAILURE() << name << " was written";
    } catch (const InputError& error) {
      EXPECT_NE(std::string(error.what()).find("cannot write"), std::string::npos) << error.what();
    }
  }
}

TEST(ImageIo, SrgbCurve) {
  EXPECT_DOUBLE_EQ(linearToSrgb(0.0), 0.0);
  EXPECT_NEAR(linearToSrgb(1.0), 1.0, 1e-12);
  EXPECT_NEAR(linearToSrgb(0.18), 0.4614, 1e-3);
}

}  // namespace
}  // namespace cellproj
