#include "engine/io/image_io.h"

#include <OpenImageIO/imageio.h>

#include <algorithm>
#include <cmath>
#include <memory>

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

}  // namespace

double linearToSrgb(double linear) {
  linear = std::clamp(linear, 0.0, 1.0);
  return linear <= 0.0031308 ? 12.92 * linear : 1.055 * std::pow(linear, 1.0 / 2.4) - 0.055;
}

void writeImage(const std::string& path, const Image& image, const Vec3& background) {
  const std::string ext = extensionOf(path);
  if (ext != "exr" && ext != "png") throw InputError(path, "", "output must end in .exr or .png");
  std::unique_ptr<OIIO::ImageOutput> out = OIIO::ImageOutput::create(path);
  if (!out) throw InputError(path, "", "cannot create an image writer: " + OIIO::geterror());
  bool ok;
  if (ext == "exr") {
    OIIO::ImageSpec spec(image.width, image.height, 4, OIIO::TypeDesc::FLOAT);
    spec.attribute("oiio:UnassociatedAlpha", 0);
    spec.attribute("compression", "zip");
    ok = out->open(path, spec) && out->write_image(OIIO::TypeDesc::FLOAT, image.pixels.data());
  } else {
    std::vector<uint8_t> rgb(size_t(image.width) * size_t(image.height) * 3);
    for (size_t k = 0; k < image.pixels.size(); ++k) {
      const glm::vec4& p = image.pixels[k];
      for (int c = 0; c < 3; ++c) {
        const double composited = double(p[c]) + (1.0 - double(p.a)) * background[c];
        rgb[3 * k + size_t(c)] = uint8_t(std::lround(255.0 * linearToSrgb(composited)));
      }
    }
    OIIO::ImageSpec spec(image.width, image.height, 3, OIIO::TypeDesc::UINT8);
    ok = out->open(path, spec) && out->write_image(OIIO::TypeDesc::UINT8, rgb.data());
  }
  ok = out->close() && ok;
  if (!ok) throw InputError(path, "", "cannot write: " + out->geterror());
}

Image readImage(const std::string& path) {
  std::unique_ptr<OIIO::ImageInput> in = OIIO::ImageInput::open(path);
  if (!in) throw InputError(path, "", "cannot read the image: " + OIIO::geterror());
  const OIIO::ImageSpec& spec = in->spec();
  if (spec.width <= 0 || spec.height <= 0 || spec.width > 65536 || spec.height > 65536 || spec.nchannels < 1)
    throw InputError(path, "", "unsupported image size or channels");
  const int channels = spec.nchannels;
  std::vector<float> data(size_t(spec.width) * size_t(spec.height) * size_t(channels));
  if (!in->read_image(0, 0, 0, channels, OIIO::TypeDesc::FLOAT, data.data()))
    throw InputError(path, "", "cannot read the image: " + in->geterror());
  const bool srgb = extensionOf(path) == "png";
  Image image(spec.width, spec.height);
  for (size_t k = 0; k < image.pixels.size(); ++k) {
    glm::vec4 p(0, 0, 0, 1);
    for (int c = 0; c < std::min(channels, 4); ++c) {
      float v = data[k * size_t(channels) + size_t(c)];
      if (srgb && c < 3) v = float(v <= 0.04045f ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4));
      p[c] = v;
    }
    if (channels < 3) p.g = p.b = p.r;
    image.pixels[k] = p;
  }
  return image;
}

}  // namespace cellproj
