// Image files (DESIGN.md §5). EXR: linear float RGBA, premultiplied,
// A = opacity, as rendered. PNG: the image composited over the background,
// sRGB-encoded, 8 bits, RGB. The format follows the extension.
#pragma once

#include <string>

#include "engine/core/image.h"
#include "engine/core/math.h"

namespace cellproj {

// InputError (naming the path) for an unknown extension or a failed write.
void writeImage(const std::string& path, const Image& image, const Vec3& background);

// Reads an EXR or PNG back as float RGBA (PNG: decoded from sRGB, alpha 1
// when it has none). InputError when it cannot.
Image readImage(const std::string& path);

// sRGB transfer, [0, 1] -> [0, 1].
double linearToSrgb(double linear);

}  // namespace cellproj
