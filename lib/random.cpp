#include "lib/random.h"

#include <array>
#include <cmath>

namespace emadiag {
namespace {

// Ziggurat tables for the standard normal: x[i] are the layer edges (x[0] = the base strip's
// equivalent width, x[128] = 0), f[i] = exp(-x[i]^2 / 2).
struct Ziggurat {
  static constexpr int kLayers = 128;
  static constexpr double kR = 3.442619855899;  // rightmost edge
  static constexpr double kArea = 9.91256303526217e-3;
  std::array<double, kLayers + 1> x{}, f{};
  Ziggurat() {
    const double fr = std::exp(-0.5 * kR * kR);
    x[0] = kArea / fr;
    x[1] = kR;
    for (int i = 2; i < kLayers; ++i)
      x[i] = std::sqrt(-2.0 * std::log(kArea / x[i - 1] + std::exp(-0.5 * x[i - 1] * x[i - 1])));
    x[kLayers] = 0.0;
    for (int i = 0; i <= kLayers; ++i) f[i] = std::exp(-0.5 * x[i] * x[i]);
    f[0] = fr;  // the base strip's density at its edge
  }
};

const Ziggurat& ziggurat() {
  static const Ziggurat z;
  return z;
}

}  // namespace

double Rng::normal() {
  const Ziggurat& z = ziggurat();
  for (;;) {
    const std::uint64_t bits = next();
    const int i = static_cast<int>(bits & 127u);
    const double sign = (bits & 128u) ? -1.0 : 1.0;
    const double u = static_cast<double>(bits >> 11) * 0x1.0p-53;  // [0, 1)
    const double x = u * z.x[i];
    if (x < z.x[i + 1]) return sign * x;  // inside the rectangle under the next layer
    if (i == 0) {
      // The tail beyond R (Marsaglia's method).
      double xt, yt;
      do {
        double u1 = uniform();
        while (u1 <= 0.0) u1 = uniform();
        double u2 = uniform();
        while (u2 <= 0.0) u2 = uniform();
        xt = -std::log(u1) / Ziggurat::kR;
        yt = -std::log(u2);
      } while (2.0 * yt < xt * xt);
      return sign * (Ziggurat::kR + xt);
    }
    // The wedge: accept under the density.
    const double y = z.f[i] + uniform() * (z.f[i + 1] - z.f[i]);
    if (y < std::exp(-0.5 * x * x)) return sign * x;
  }
}

}  // namespace emadiag
