// Synthetic RGB-D views of simple coloured objects on a floor, for tests that need no data.
#pragma once

#include "sos_cpp/near/cloud.h"

#include <Eigen/Geometry>

#include <cmath>
#include <random>

namespace sos {
namespace near {
namespace synthetic {

// Box: a 16 x 6 x 12 cm packet; Cylinder: a can; Post: 5 x 5 cm, 1 m tall (a table leg).
enum class Shape { Box, Cylinder, Post };

// Camera (optical frame: x right, y down, z forward) at distance d and bearing `bearing_deg`
// from the world origin, at height h, looking at the origin. Returns camera-in-world pose.
inline Eigen::Affine3f lookAt(float d, float bearing_deg, float h = 0.6f) {
  const float a = bearing_deg * static_cast<float>(M_PI) / 180.0f;
  const Eigen::Vector3f c(d * std::cos(a), d * std::sin(a), h);
  const Eigen::Vector3f f = (Eigen::Vector3f(0, 0, 0.05f) - c).normalized();
  const Eigen::Vector3f x = f.cross(Eigen::Vector3f::UnitZ()).normalized();
  const Eigen::Vector3f y = f.cross(x);
  Eigen::Matrix3f r;
  r.col(0) = x;
  r.col(1) = y;
  r.col(2) = f;
  Eigen::Affine3f t = Eigen::Affine3f::Identity();
  t.translate(c);
  t.rotate(r);
  return t;
}

inline PointT colored(const Eigen::Vector3f& v, uint8_t r, uint8_t g, uint8_t b) {
  PointT p;
  p.getVector3fMap() = v;
  p.r = r;
  p.g = g;
  p.b = b;
  p.a = 255;
  return p;
}

// A view of `shape` standing at `at` (world) with the floor around it, in the camera frame of
// `pose`; `noise` is the depth noise sigma (m). The cloud's VIEWPOINT is `pose`.
inline Cloud::Ptr view(Shape shape, const Eigen::Affine3f& pose, const Eigen::Vector3f& at,
                       float noise = 0.002f, unsigned seed = 1, bool with_floor = true) {
  std::mt19937 rng(seed);
  std::normal_distribution<float> gauss(0.0f, noise);
  Cloud world;
  const Eigen::Vector3f cam = pose.translation();
  const float step = 0.004f;
  auto add = [&](const Eigen::Vector3f& p, const Eigen::Vector3f& n, uint8_t r, uint8_t g,
                 uint8_t b) {
    if (n.dot(cam - p) <= 0.0f) return;  // back face
    world.push_back(colored(p, r, g, b));
  };
  if (shape == Shape::Box || shape == Shape::Post) {
    const bool post = shape == Shape::Post;
    const float sx = post ? 0.05f : 0.16f, sy = post ? 0.05f : 0.06f, sz = post ? 1.0f : 0.12f;
    for (float u = -sx / 2; u <= sx / 2; u += step) {
      for (float w = 0; w <= sz; w += step) {
        const uint8_t band = static_cast<uint8_t>(static_cast<int>(w / 0.03f) % 2 ? 220 : 40);
        add(at + Eigen::Vector3f(u, sy / 2, w), Eigen::Vector3f::UnitY(), 200, band, 30);
        add(at + Eigen::Vector3f(u, -sy / 2, w), -Eigen::Vector3f::UnitY(), 200, band, 30);
      }
      for (float v = -sy / 2; v <= sy / 2; v += step) {
        add(at + Eigen::Vector3f(u, v, sz), Eigen::Vector3f::UnitZ(), 240, 240, 240);
      }
    }
    for (float v = -sy / 2; v <= sy / 2; v += step) {
      for (float w = 0; w <= sz; w += step) {
        add(at + Eigen::Vector3f(sx / 2, v, w), Eigen::Vector3f::UnitX(), 30, 30, 200);
        add(at + Eigen::Vector3f(-sx / 2, v, w), -Eigen::Vector3f::UnitX(), 30, 30, 200);
      }
    }
  } else {
    const float r = 0.04f, h = 0.14f;  // a can
    const int n = static_cast<int>(2 * M_PI * r / step);
    for (int i = 0; i < n; ++i) {
      const float a = 2.0f * static_cast<float>(M_PI) * i / n;
      const Eigen::Vector3f dir(std::cos(a), std::sin(a), 0.0f);
      for (float w = 0; w <= h; w += step) {
        const bool label = w > 0.04f && w < 0.10f;
        add(at + r * dir + Eigen::Vector3f(0, 0, w), dir, label ? 250 : 30, label ? 230 : 140,
            label ? 20 : 60);
      }
    }
    for (float u = -r; u <= r; u += step) {
      for (float v = -r; v <= r; v += step) {
        if (u * u + v * v <= r * r) {
          add(at + Eigen::Vector3f(u, v, h), Eigen::Vector3f::UnitZ(), 180, 180, 190);
        }
      }
    }
  }
  if (with_floor) {
    for (float u = -0.4f; u <= 0.4f; u += 0.008f) {
      for (float v = -0.4f; v <= 0.4f; v += 0.008f) {
        if (std::fabs(u) < 0.1f && std::fabs(v) < 0.1f) continue;  // under the object
        world.push_back(colored(at + Eigen::Vector3f(u, v, 0.0f), 120, 100, 80));
      }
    }
  }
  Cloud::Ptr out(new Cloud);
  const Eigen::Affine3f inv = pose.inverse();
  for (const auto& p : world.points) {
    PointT q = p;
    Eigen::Vector3f c = inv * p.getVector3fMap();
    c *= 1.0f + gauss(rng) / std::max(c.z(), 0.1f);  // noise along the viewing ray
    q.getVector3fMap() = c;
    out->push_back(q);
  }
  out->width = out->size();
  out->height = 1;
  out->sensor_origin_.head<3>() = pose.translation();
  out->sensor_orientation_ = Eigen::Quaternionf(pose.rotation());
  return out;
}

}  // namespace synthetic
}  // namespace near
}  // namespace sos
