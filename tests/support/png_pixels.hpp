#pragma once
// A PNG file decoded into RGB pixels (stb_image, libstb-dev), for the tests of the tool's
// pictures. Whoever includes this links PkgConfig::STB.

#include <stb/stb_image.h>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace rstar::test {

struct Pixel {
  std::uint8_t r = 0;
  std::uint8_t g = 0;
  std::uint8_t b = 0;
  friend bool operator==(const Pixel&, const Pixel&) = default;
};

class PngPixels {
 public:
  /// Throws std::runtime_error when the file is not a PNG stb_image can read.
  explicit PngPixels(const std::string& file) {
    int channels = 0;
    const std::unique_ptr<stbi_uc, void (*)(void*)> data(
        stbi_load(file.c_str(), &width_, &height_, &channels, 3), stbi_image_free);
    if (!data) throw std::runtime_error("cannot decode " + file + ": " + stbi_failure_reason());
    rgb_.assign(data.get(), data.get() + static_cast<std::size_t>(width_) * height_ * 3);
  }
  int width() const { return width_; }
  int height() const { return height_; }
  Pixel at(int x, int y) const {
    const std::size_t i = (static_cast<std::size_t>(y) * width_ + x) * 3;
    return {rgb_.at(i), rgb_.at(i + 1), rgb_.at(i + 2)};
  }

 private:
  int width_ = 0;
  int height_ = 0;
  std::vector<std::uint8_t> rgb_;
};

}  // namespace rstar::test
