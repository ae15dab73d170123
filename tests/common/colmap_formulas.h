// COLMAP's camera models written out as COLMAP 3.8's src/base/camera_models.h has them, and the
// later ones (11..16) as later COLMAP's src/colmap/sensor/models.h has them: the independent
// oracle of se3ba's camera models (camera_models_test) and of its costs against
// COLMAP itself (colmap_oracle_test).
#pragma once

#include <ceres/jet.h>

#include <limits>

namespace se3ba::testing {

// (du, dv) of COLMAP's θ-polynomial fisheyes: off the axis (r > DBL_EPSILON) θ = atan(r),
// θ_d = θ·(1 + k[0]·θ² + k[1]·θ⁴ + …) with the first n of k, (du, dv) = (u, v)·(θ_d / r − 1);
// 0 on it.
template <typename T>
void colmap_fisheye_distortion(const T& u, const T& v, const T* k, int n, T* du, T* dv) {
  const T r = ceres::sqrt(u * u + v * v);
  *du = *dv = T(0);
  if (!(r > T(std::numeric_limits<double>::epsilon()))) return;
  const T theta = ceres::atan(r);
  const T t2 = theta * theta;
  T polynomial = T(1), t_power = t2;
  for (int i = 0; i < n; ++i, t_power *= t2) polynomial += k[i] * t_power;
  const T thetad = theta * polynomial;
  *du = u * thetad / r - u;
  *dv = v * thetad / r - v;
}

// COLMAP's FisheyeFromNormal: (uu, vv) = (u, v)·θ / r off the axis (r > DBL_EPSILON), θ = atan(r);
// (u, v) on it.
template <typename T>
void colmap_fisheye_from_normal(const T& u, const T& v, T* uu, T* vv) {
  const T r = ceres::sqrt(u * u + v * v);
  *uu = u;
  *vv = v;
  if (r > T(std::numeric_limits<double>::epsilon())) {
    const T theta = ceres::atan(r);
    *uu = theta * u / r;
    *vv = theta * v / r;
  }
}

// uv of a camera-frame point as COLMAP's camera_models.h defines it: (u, v) = (X/Z, Y/Z), the
// distortion added to (u, v), then focal length and principal point.
template <typename T>
void colmap_cam_to_img(int model_id, const T* k, const T* P, T* uv) {
  const T u = P[0] / P[2], v = P[1] / P[2];
  const T u2 = u * u, v2 = v * v, uv_ = u * v, r2 = u2 + v2;
  switch (model_id) {
    case 0:  // SIMPLE_PINHOLE f, cx, cy
      uv[0] = k[0] * u + k[1];
      uv[1] = k[0] * v + k[2];
      return;
    case 1:  // PINHOLE fx, fy, cx, cy
      uv[0] = k[0] * u + k[2];
      uv[1] = k[1] * v + k[3];
      return;
    case 2: {  // SIMPLE_RADIAL f, cx, cy, k
      const T radial = k[3] * r2;
      uv[0] = k[0] * (u + u * radial) + k[1];
      uv[1] = k[0] * (v + v * radial) + k[2];
      return;
    }
    case 3: {  // RADIAL f, cx, cy, k1, k2
      const T radial = k[3] * r2 + k[4] * r2 * r2;
      uv[0] = k[0] * (u + u * radial) + k[1];
      uv[1] = k[0] * (v + v * radial) + k[2];
      return;
    }
    case 4: {  // OPENCV fx, fy, cx, cy, k1, k2, p1, p2
      const T radial = k[4] * r2 + k[5] * r2 * r2;
      const T du = u * radial + T(2) * k[6] * uv_ + k[7] * (r2 + T(2) * u2);
      const T dv = v * radial + T(2) * k[7] * uv_ + k[6] * (r2 + T(2) * v2);
      uv[0] = k[0] * (u + du) + k[2];
      uv[1] = k[1] * (v + dv) + k[3];
      return;
    }
    case 5: {  // OPENCV_FISHEYE fx, fy, cx, cy, k1, k2, k3, k4
      T du, dv;
      colmap_fisheye_distortion(u, v, k + 4, 4, &du, &dv);
      uv[0] = k[0] * (u + du) + k[2];
      uv[1] = k[1] * (v + dv) + k[3];
      return;
    }
    case 6: {  // FULL_OPENCV fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, k5, k6
      const T r4 = r2 * r2, r6 = r4 * r2;
      const T radial =
          (T(1) + k[4] * r2 + k[5] * r4 + k[8] * r6) / (T(1) + k[9] * r2 + k[10] * r4 + k[11] * r6);
      const T du = u * radial + T(2) * k[6] * uv_ + k[7] * (r2 + T(2) * u2) - u;
      const T dv = v * radial + T(2) * k[7] * uv_ + k[6] * (r2 + T(2) * v2) - v;
      uv[0] = k[0] * (u + du) + k[2];
      uv[1] = k[1] * (v + dv) + k[3];
      return;
    }
    case 7: {  // FOV fx, fy, cx, cy, omega: (x, y) = (u, v)·factor, COLMAP's series below 1e-4
      const T omega = k[4], omega2 = omega * omega;
      T factor;
      if (omega2 < T(1e-4)) {
        factor = (omega2 * r2) / T(3) - omega2 / T(12) + T(1);
      } else if (r2 < T(1e-4)) {
        const T tan_half = ceres::tan(omega / T(2));
        factor = (T(-2) * tan_half * (T(4) * r2 * tan_half * tan_half - T(3))) / (T(3) * omega);
      } else {
        const T r = ceres::sqrt(r2);
        factor = ceres::atan(r * T(2) * ceres::tan(omega / T(2))) / (r * omega);
      }
      uv[0] = k[0] * (u * factor) + k[2];
      uv[1] = k[1] * (v * factor) + k[3];
      return;
    }
    case 8:    // SIMPLE_RADIAL_FISHEYE f, cx, cy, k
    case 9: {  // RADIAL_FISHEYE f, cx, cy, k1, k2
      T du, dv;
      colmap_fisheye_distortion(u, v, k + 3, model_id == 8 ? 1 : 2, &du, &dv);
      uv[0] = k[0] * (u + du) + k[1];
      uv[1] = k[0] * (v + dv) + k[2];
      return;
    }
    case 10: {  // THIN_PRISM_FISHEYE fx, fy, cx, cy, k1, k2, p1, p2, k3, k4, sx1, sy1
      T uu, vv;
      colmap_fisheye_from_normal(u, v, &uu, &vv);
      const T w2 = uu * uu + vv * vv, w4 = w2 * w2, w6 = w4 * w2, w8 = w6 * w2;
      const T radial = k[4] * w2 + k[5] * w4 + k[8] * w6 + k[9] * w8;
      const T du = uu * radial + T(2) * k[6] * uu * vv + k[7] * (w2 + T(2) * uu * uu) + k[10] * w2;
      const T dv = vv * radial + T(2) * k[7] * uu * vv + k[6] * (w2 + T(2) * vv * vv) + k[11] * w2;
      uv[0] = k[0] * (uu + du) + k[2];
      uv[1] = k[1] * (vv + dv) + k[3];
      return;
    }
    // The models later COLMAP versions add (src/colmap/sensor/models.h).
    case 11: {  // RAD_TAN_THIN_PRISM_FISHEYE fx, fy, cx, cy, k0..k5, p0, p1, s0..s3
      T uu, vv;
      colmap_fisheye_from_normal(u, v, &uu, &vv);
      const T theta2 = uu * uu + vv * vv;
      T th_radial = T(1), theta_power = T(1);
      for (int i = 0; i < 6; ++i) {
        theta_power *= theta2;
        th_radial += k[4 + i] * theta_power;
      }
      const T x = th_radial * uu, y = th_radial * vv;
      const T w2 = x * x + y * y, w4 = w2 * w2;
      const T dx = T(2) * k[11] * x * y + k[10] * (w2 + T(2) * x * x) + k[12] * w2 + k[13] * w4;
      const T dy = T(2) * k[10] * x * y + k[11] * (w2 + T(2) * y * y) + k[14] * w2 + k[15] * w4;
      uv[0] = k[0] * (x + dx) + k[2];
      uv[1] = k[1] * (y + dy) + k[3];
      return;
    }
    case 12:    // SIMPLE_DIVISION f, cx, cy, k
    case 13: {  // DIVISION fx, fy, cx, cy, k: on (X, Y, Z), r = 2 / (Z + √(Z² − 4k·ρ²))
      const int n = model_id == 12 ? 1 : 2;
      const T rho2 = P[0] * P[0] + P[1] * P[1];
      const T r = T(2) / (P[2] + ceres::sqrt(P[2] * P[2] - T(4) * rho2 * k[n + 2]));
      uv[0] = k[0] * r * P[0] + k[n];
      uv[1] = k[n - 1] * r * P[1] + k[n + 1];
      return;
    }
    case 14:    // SIMPLE_FISHEYE f, cx, cy
    case 15: {  // FISHEYE fx, fy, cx, cy
      const int n = model_id == 14 ? 1 : 2;
      T uu, vv;
      colmap_fisheye_from_normal(u, v, &uu, &vv);
      uv[0] = k[0] * uu + k[n];
      uv[1] = k[n - 1] * vv + k[n + 1];
      return;
    }
    case 16: {  // EUCM fx, fy, cx, cy, alpha, beta: on (X, Y, Z)
      const T rho = ceres::sqrt(k[5] * (P[0] * P[0] + P[1] * P[1]) + P[2] * P[2]);
      const T den = k[4] * rho + (T(1) - k[4]) * P[2];
      uv[0] = k[0] * (P[0] / den) + k[2];
      uv[1] = k[1] * (P[1] / den) + k[3];
      return;
    }
  }
}

}  // namespace se3ba::testing
