// Image files through OpenEXR and libpng directly. OpenImageIO did the same
// in two calls, but linking it loads 261 shared libraries, 0.4 s at every
// start of every command (issue 14 item 5).
#include "engine/io/image_io.h"

#include <ImfChannelList.h>
#include <ImfFrameBuffer.h>
#include <ImfHeader.h>
#include <ImfInputFile.h>
#include <ImfOutputFile.h>
#include <png.h>

#include <algorithm>
#include <cmath>
#include <exception>

#include "engine/core/error.h"

namespace cellproj {

namespace {

std::string extensionOf(const std::string& path) {
  const size_t dot = path.find_last_of('.');
  if (dot == std::string::npos) return "";
  std::string ext = path.substr(dot + 1);
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

double srgbToLinear(double v) { return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4); }

// The four channels of `pixels` (RGBA floats, row 0 at the top, as EXR
// stores them) as slices of one frame buffer.
Imf::FrameBuffer rgbaSlices(glm::vec4* pixels, int width) {
  Imf::FrameBuffer buffer;
  const size_t pixel = sizeof(glm::vec4), row = pixel * size_t(width);
  static const char* kNames[4] = {"R", "G", "B", "A"};
  for (int c = 0; c < 4; ++c)
    buffer.insert(kNames[c], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(&pixels[0][c]), pixel, row, 1, 1,
                                        c == 3 ? 1.0 : 0.0));
  return buffer;
}

void writeExr(const std::string& path, const Image& image) {
  Imf::Header header(image.width, image.height);
  header.compression() = Imf::ZIP_COMPRESSION;
  for (const char* name : {"R", "G", "B", "A"}) header.channels().insert(name, Imf::Channel(Imf::FLOAT));
  Imf::OutputFile file(path.c_str(), header);
  file.setFrameBuffer(rgbaSlices(const_cast<glm::vec4*>(image.pixels.data()), image.width));
  file.writePixels(image.height);
}

Image readExr(const std::string& path) {
  Imf::InputFile file(path.c_str());
  const Imath::Box2i window = file.header().dataWindow();
  const int64_t width = int64_t(window.max.x) - window.min.x + 1, height = int64_t(window.max.y) - window.min.y + 1;
  if (width <= 0 || height <= 0 || width > 65536 || height > 65536)
    throw InputError(path, "", concat("unsupported image size ", width, " x ", height));
  Image image(static_cast<int>(width), static_cast<int>(height));
  // A slice's base is where pixel (0, 0) of the file's coordinates would
  // be; the data window may start elsewhere. A grey image (Y) is read as R.
  glm::vec4* origin = image.pixels.data() - (int64_t(window.min.y) * width + window.min.x);
  Imf::FrameBuffer buffer = rgbaSlices(origin, int(width));
  const bool grey = !file.header().channels().findChannel("R") && file.header().channels().findChannel("Y");
  if (grey)
    buffer.insert("Y", Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(&origin[0].r), sizeof(glm::vec4),
                                  sizeof(glm::vec4) * size_t(width)));
  file.setFrameBuffer(buffer);
  file.readPixels(window.min.y, window.max.y);
  if (grey)
    for (glm::vec4& p : image.pixels) p.g = p.b = p.r;
  return image;
}

}  // namespace

double linearToSrgb(double linear) {
  linear = std::clamp(linear, 0.0, 1.0);
  return linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1.0 / 2.4) - 0.055;
}

void writeImage(const std::string& path, const Image& image, const Vec3& background) {
  const std::string ext = extensionOf(path);
  if (ext != "exr" && ext != "png") throw InputError(path, "", "output must end in .exr or .png");
  if (ext == "exr") {
    try {
      writeExr(path, image);
    } catch (const std::exception& error) {
      throw InputError(path, "", concat("cannot write: ", error.what()));
    }
    return;
  }
  std::vector<uint8_t> rgb(size_t(image.width) * size_t(image.height) * 3);
  for (size_t k = 0; k < image.pixels.size(); ++k) {
    const glm::vec4& p = image.pixels[k];
    for (int c = 0; c < 3; ++c) {
      const double composited = double(p[c]) + (1.0 - double(p.a)) * background[c];
      rgb[3 * k + size_t(c)] = uint8_t(std::lround(255.0 * linearToSrgb(composited)));
    }
  }
  // libpng's simplified API: 8-bit RGB, sRGB (its default for 8 bits).
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  png.width = png_uint_32(image.width);
  png.height = png_uint_32(image.height);
  png.format = PNG_FORMAT_RGB;
  if (!png_image_write_to_file(&png, path.c_str(), 0, rgb.data(), 0, nullptr))
    throw InputError(path, "", concat("cannot write: ", png.message));
}

Image readImage(const std::string& path) {
  if (extensionOf(path) == "exr") {
    try {
      return readExr(path);
    } catch (const InputError&) {
      throw;
    } catch (const std::exception& error) {
      throw InputError(path, "", concat("cannot read the image: ", error.what()));
    }
  }
  png_image png{};
  png.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&png, path.c_str()))
    throw InputError(path, "", concat("cannot read the image: ", png.message));
  if (png.width == 0 || png.height == 0 || png.width > 65536 || png.height > 65536) {
    png_image_free(&png);
    throw InputError(path, "", concat("unsupported image size ", png.width, " x ", png.height));
  }
  // Read as 8-bit RGBA (grey spread to RGB, alpha 1 where it has none),
  // sRGB-decoded below.
  png.format = PNG_FORMAT_RGBA;
  std::vector<uint8_t> rgba(PNG_IMAGE_SIZE(png));
  if (!png_image_finish_read(&png, nullptr, rgba.data(), 0, nullptr))
    throw InputError(path, "", concat("cannot read the image: ", png.message));
  Image image(static_cast<int>(png.width), static_cast<int>(png.height));
  for (size_t k = 0; k < image.pixels.size(); ++k)
    image.pixels[k] = glm::vec4(float(srgbToLinear(rgba[4 * k] / 255.0)), float(srgbToLinear(rgba[4 * k + 1] / 255.0)),
                                float(srgbToLinear(rgba[4 * k + 2] / 255.0)), float(rgba[4 * k + 3] / 255.0));
  return image;
}

}  // namespace cellproj
