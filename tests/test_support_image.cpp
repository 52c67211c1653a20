// test_support.h's image helper, in a file of its own: it alone needs OpenImageIO, and the test
// executables that never call it do not load that library (tests/CMakeLists.txt says why).
#include "test_support.h"

#include "render/image_io.h"

namespace facerad::test {

double mean_luminance(const std::filesystem::path& image_path) {
  const Image image = read_image(image_path);
  double sum = 0.0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const Rgb c = image.rgb(x, y);
      sum += (c[0] + c[1] + c[2]) / 3.0;
    }
  return sum / (double(image.width) * image.height);
}

}  // namespace facerad::test
