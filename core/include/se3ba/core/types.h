// Fixed-size Eigen types and the three pose storages used across se3ba.
//
// Storage layouts (fixed by docs/design.md; every module follows them):
//   PoseYPR  = [x y z yaw pitch roll],  R = Rz(yaw)·Ry(pitch)·Rx(roll)   [Blanco10, (2.18)]
//   PoseQuat = [x y z qr qx qy qz],     q = qr + qx·i + qy·j + qz·k      [Blanco10, §1.2.2]
//   PoseMat  = [R | t], the top 3×4 block of the 4×4 homogeneous matrix  [Blanco10, §1.2.3]
//   Quat     = [qr qx qy qz]
//   vec(PoseMat) = column-major 12-vector [r1; r2; r3; t]                [Blanco10, §7.2]
//   se(3) tangent = [t; ω], translation first                            [Blanco10, (9.18)]
// Every type has a scalar-templated form (suffix T) so Ceres Jets flow through the forward
// functions; the double aliases are what most code uses.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross(), Quaternion: used throughout

namespace se3ba {

template <typename T, int R, int C>
using MatT = Eigen::Matrix<T, R, C,
                           (C == 1 && R != 1)   ? Eigen::ColMajor
                           : (R == 1 && C != 1) ? Eigen::RowMajor
                                                : Eigen::ColMajor>;
template <typename T, int N>
using VecT = Eigen::Matrix<T, N, 1>;

template <typename T>
using Vec2T = VecT<T, 2>;
template <typename T>
using Vec3T = VecT<T, 3>;
template <typename T>
using Vec4T = VecT<T, 4>;
template <typename T>
using Vec6T = VecT<T, 6>;
template <typename T>
using Vec7T = VecT<T, 7>;
template <typename T>
using Vec12T = VecT<T, 12>;
template <typename T>
using Mat3T = MatT<T, 3, 3>;
template <typename T>
using Mat4T = MatT<T, 4, 4>;
template <typename T>
using Mat34T = MatT<T, 3, 4>;

template <typename T>
using QuatT = Vec4T<T>;  // [qr qx qy qz]
template <typename T>
using PoseYPRT = Vec6T<T>;  // [x y z yaw pitch roll]
template <typename T>
using PoseQuatT = Vec7T<T>;  // [x y z qr qx qy qz]
template <typename T>
using PoseMatT = Mat34T<T>;  // [R | t]

template <int R, int C>
using Mat = MatT<double, R, C>;
template <int N>
using Vec = VecT<double, N>;

using Vec2 = Vec<2>;
using Vec3 = Vec<3>;
using Vec4 = Vec<4>;
using Vec6 = Vec<6>;
using Vec7 = Vec<7>;
using Vec12 = Vec<12>;
using Mat2 = Mat<2, 2>;
using Mat3 = Mat<3, 3>;
using Mat4 = Mat<4, 4>;
using Mat6 = Mat<6, 6>;
using Mat7 = Mat<7, 7>;
using Mat12 = Mat<12, 12>;
using Mat34 = Mat<3, 4>;

using Quat = QuatT<double>;
using PoseYPR = PoseYPRT<double>;
using PoseQuat = PoseQuatT<double>;
using PoseMat = PoseMatT<double>;

}  // namespace se3ba
