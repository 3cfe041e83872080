#pragma once
// The analytic clear sky (Sky::model = analytic): the Perez et al. (1993) all-weather
// luminance distribution F(θ, γ) = (1 + A·e^(B/cos θ))·(1 + C·e^(D·γ) + E·cos²γ) with the
// coefficients Preetham, Shirley and Smits (1999) fitted for luminance Y by turbidity T,
// scaled so that the horizon's mean over azimuth is Sky::horizon_radiance (as a camera's
// exposure would put it, whatever the sun's height): L = Lh·F(θ, γ)/mean F(90°, ·). θ: zenith
// angle of the ray, γ: angle to the sun, θs: the sun's zenith angle (clamped to the
// horizon for a sun below it). Rays below the horizon take the horizon's value (the
// haze airlight). docs/render.md, "Sky".

#include <algorithm>
#include <cmath>
#include <glm/glm.hpp>

#include "daasim/render/view.h"

namespace daasim::render::internal {

struct PerezSky {
  double A = 0, B = 0, C = 0, D = 0, E = 0, scale = 1;
  glm::dvec3 sun{0, 0, 1};

  void Set(const Sky& sky, const glm::dvec3& sun_dir) {
    const double T = sky.turbidity;
    A = 0.1787 * T - 1.4630;
    B = -0.3554 * T + 0.4275;
    C = -0.0227 * T + 5.3251;
    D = 0.1206 * T - 2.5771;
    E = -0.0670 * T + 0.3703;
    // The sun's direction for the model: at or above the horizon.
    const glm::dvec3 up(sun_dir.x, sun_dir.y, std::max(sun_dir.z, 0.0));
    sun = glm::length(up) > 1e-9 ? glm::normalize(up) : glm::dvec3(0, 1, 0);
    double mean = 0;
    for (int i = 0; i < 64; ++i) {
      const double az = (i + 0.5) * (2.0 * M_PI / 64);
      mean += F(0.0, std::cos(az) * std::hypot(sun.x, sun.y)) / 64;
    }
    scale = sky.horizon_radiance / mean;
  }
  // cos θ is clamped to 0.01 (e^(B/0.01) is 0 to double precision for every T fitted).
  double F(double cos_theta, double cos_gamma) const {
    const double ct = std::max(cos_theta, 0.01);
    const double cg = std::clamp(cos_gamma, -1.0, 1.0);
    return (1.0 + A * std::exp(B / ct)) * (1.0 + C * std::exp(D * std::acos(cg)) + E * cg * cg);
  }
  double Radiance(const glm::dvec3& d) const { return scale * F(d.z, glm::dot(d, sun)); }
  // The horizon (θ = 90°) at cos γ = cos_gamma: the haze airlight.
  double Horizon(double cos_gamma) const { return scale * F(0.0, cos_gamma); }
};

}  // namespace daasim::render::internal
