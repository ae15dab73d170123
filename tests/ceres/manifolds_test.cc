// Tests of the SE(3) ceres::Manifold classes (se3ba/ceres/manifolds.h): Ceres' manifold
// invariants, Plus against the group product, PlusJacobian/MinusJacobian against central
// differences, Jets and the pseudo-inverse, the direct RightMultiplyByPlusJacobian, staying on
// the manifold over 10⁶ updates, the Eigen quaternion layout and make_se3_manifold.
#include "se3ba/ceres/manifolds.h"

#include <ceres/manifold_test_utils.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <sstream>
#include <typeinfo>

#include "common/matchers.h"
#include "common/numeric_diff.h"
#include "se3ba/core/errors.h"
#include "se3ba/core/lie.h"
#include "se3ba/core/matrix_ops.h"
#include "se3ba/core/quaternion.h"

// In the helpers' namespace (tests/common): they need no using-declarations.
namespace se3ba::testing {
namespace {

constexpr double kPi = 3.14159265358979323846;

// Tolerance of EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD (one value for all its checks). Measured on
// the points below: every check of every manifold passes at 3e-12; the binding one is
// HasCorrectMinusJacobianAt (Ridders differences of Minus, ~2.2e-12 on the matrix storage), the
// log round trips near π stay below 1e-12. 1e-10 leaves a margin for other compilers and flags.
constexpr double kInvariantsTolerance = 1e-10;

enum class Storage { kMatrix, kQuat, kEigenQuat, kDecoupled };

constexpr int ambient_size(Storage s) {
  return (s == Storage::kQuat || s == Storage::kEigenQuat) ? 7 : 12;
}

template <class ManifoldT, Storage St, UpdateSide S>
struct Case {
  using Manifold = ManifoldT;
  static constexpr Storage kStorage = St;
  static constexpr UpdateSide kSide = S;
  static constexpr int kAmbient = ambient_size(St);
  using Ambient = Vec<kAmbient>;
};

// Ambient vector of the pose (q, t) in a storage (q = [qr qx qy qz], sign kept).
template <Storage St, typename T>
VecT<T, ambient_size(St)> to_ambient(const QuatT<T>& q, const Vec3T<T>& t) {
  VecT<T, ambient_size(St)> x;
  if constexpr (St == Storage::kQuat) {
    x << t, q;
  } else if constexpr (St == Storage::kEigenQuat) {
    x << t, q[1], q[2], q[3], q[0];
  } else {
    PoseMatT<T> m;
    m << quat_to_rotation(q), t;
    x = vec(m);
  }
  return x;
}

// The pose [R | t] an ambient vector stores.
template <Storage St, int N>
PoseMat to_pose(const Vec<N>& x) {
  if constexpr (St == Storage::kQuat || St == Storage::kEigenQuat) {
    const Quat q =
        St == Storage::kQuat ? Quat(x[3], x[4], x[5], x[6]) : Quat(x[6], x[3], x[4], x[5]);
    PoseMat m;
    m << quat_to_rotation(quat_normalize(q)), x.template head<3>();
    return m;
  } else {
    return unvec(Vec12(x));
  }
}

// The update each manifold is meant to implement, written with the group operations of core
// (independent of the manifold code): e^ε·x, x·e^ε (10.6)/(10.8) or the decoupled update.
template <Storage St, UpdateSide S, typename T>
PoseMatT<T> reference_plus_pose(const PoseMatT<T>& m, const Vec6T<T>& eps) {
  if constexpr (St == Storage::kDecoupled) {
    const Mat3T<T> dR = so3_exp<T>(eps.template tail<3>());
    PoseMatT<T> out;
    out.template leftCols<3>() = S == UpdateSide::kLeft ? Mat3T<T>(dR * m.template leftCols<3>())
                                                        : Mat3T<T>(m.template leftCols<3>() * dR);
    out.col(3) = m.col(3) + eps.template head<3>();
    return out;
  } else {
    const PoseMatT<T> e = se3_exp<T>(eps);
    return S == UpdateSide::kLeft ? compose(e, m) : compose(m, e);
  }
}

// The same update in ambient coordinates (for the Jet oracle of PlusJacobian). The quaternion
// increment comes from Shepperd's method on so3_exp(ω), not from the manifold's own code path.
template <Storage St, UpdateSide S, typename T>
VecT<T, ambient_size(St)> reference_plus_ambient(const Quat& q, const Vec3& t,
                                                 const Vec6T<T>& eps) {
  const QuatT<T> qT = q.cast<T>();
  PoseMatT<T> m;
  m << quat_to_rotation(qT), t.cast<T>();
  const PoseMatT<T> out = reference_plus_pose<St, S, T>(m, eps);
  if constexpr (St == Storage::kQuat || St == Storage::kEigenQuat) {
    const QuatT<T> dq = rotation_to_quat<T>(so3_exp<T>(eps.template tail<3>()));
    const QuatT<T> q_out = S == UpdateSide::kLeft ? quat_multiply(dq, qT) : quat_multiply(qT, dq);
    return to_ambient<St, T>(q_out, Vec3T<T>(out.col(3)));
  } else {
    return vec(out);
  }
}

// Quaternion of angle θ about a random axis.
Quat quat_with_angle(std::mt19937& rng, double theta) {
  const Vec3 axis = random_vec3(rng).normalized();
  Quat q;
  q << std::cos(theta / 2), std::sin(theta / 2) * axis;
  return q;
}

// Test point i: identity, rotations within 10⁻ᵏ of π (and exactly π), or uniformly random;
// quaternion sign random (both signs must work); translations up to 10.
struct Sample {
  Quat q;
  Vec3 t;
};

Sample random_sample(std::mt19937& rng, int i) {
  Sample s;
  if (i == 0) {
    s.q = Quat(1, 0, 0, 0);
  } else if (i % 4 == 1) {
    const int k = (i / 4) % 9;
    s.q = quat_with_angle(rng, k == 0 ? kPi : kPi - std::pow(10.0, -k));
  } else {
    s.q = random_quat(rng);
  }
  if (std::bernoulli_distribution(0.5)(rng)) s.q = -s.q;
  s.t = i == 0 ? Vec3::Zero() : random_vec3(rng, 10.0);
  return s;
}

// Tangent vector with |ω| < π: half the trials within 1e-3 of π, the rest anywhere in [0, 3].
Vec6 random_delta(std::mt19937& rng, int i) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double theta = i % 2 == 0 ? kPi - 1e-3 * (0.01 + u(rng)) : 3.0 * u(rng);
  Vec6 eps;
  eps << random_vec3(rng, 3.0), theta * random_vec3(rng).normalized();
  return eps;
}

template <class C>
class Se3ManifoldTest : public ::testing::Test {
 protected:
  using Ambient = typename C::Ambient;
  static constexpr int N = C::kAmbient;
  static constexpr Storage St = C::kStorage;
  static constexpr UpdateSide S = C::kSide;

  Ambient ambient(const Sample& s) const { return to_ambient<St, double>(s.q, s.t); }
  Ambient plus(const Ambient& x, const Vec6& eps) const {
    Ambient out;
    EXPECT_TRUE(manifold_.Plus(x.data(), eps.data(), out.data()));
    return out;
  }
  Vec6 minus(const Ambient& y, const Ambient& x) const {
    Vec6 eps;
    EXPECT_TRUE(manifold_.Minus(y.data(), x.data(), eps.data()));
    return eps;
  }
  Eigen::Matrix<double, N, 6> plus_jacobian(const Ambient& x) const {
    Eigen::Matrix<double, N, 6, Eigen::RowMajor> J_x_eps;
    EXPECT_TRUE(manifold_.PlusJacobian(x.data(), J_x_eps.data()));
    return J_x_eps;
  }
  Eigen::Matrix<double, 6, N> minus_jacobian(const Ambient& x) const {
    Eigen::Matrix<double, 6, N, Eigen::RowMajor> J_eps_y;
    EXPECT_TRUE(manifold_.MinusJacobian(x.data(), J_eps_y.data()));
    return J_eps_y;
  }

  typename C::Manifold manifold_;
};

using Cases =
    ::testing::Types<Case<SE3Manifold, Storage::kMatrix, UpdateSide::kLeft>,
                     Case<SE3RightManifold, Storage::kMatrix, UpdateSide::kRight>,
                     Case<SE3QuatManifold, Storage::kQuat, UpdateSide::kLeft>,
                     Case<SE3QuatRightManifold, Storage::kQuat, UpdateSide::kRight>,
                     Case<SE3EigenQuatManifold, Storage::kEigenQuat, UpdateSide::kLeft>,
                     Case<SE3EigenQuatRightManifold, Storage::kEigenQuat, UpdateSide::kRight>,
                     Case<SE3DecoupledManifold, Storage::kDecoupled, UpdateSide::kLeft>,
                     Case<SE3DecoupledRightManifold, Storage::kDecoupled, UpdateSide::kRight>>;

class CaseNames {
 public:
  template <class C>
  static std::string GetName(int) {
    const char* storage[] = {"Matrix", "Quat", "EigenQuat", "Decoupled"};
    return std::string(storage[static_cast<int>(C::kStorage)]) +
           (C::kSide == UpdateSide::kLeft ? "Left" : "Right");
  }
};

TYPED_TEST_SUITE(Se3ManifoldTest, Cases, CaseNames);

TYPED_TEST(Se3ManifoldTest, SizesAreAmbientAndSixTangent) {
  EXPECT_EQ(this->manifold_.AmbientSize(), TypeParam::kAmbient);
  EXPECT_EQ(this->manifold_.TangentSize(), 6);
}

// Ceres' own checks (manifold_test_utils.h) at 64 points: identity, rotations near and at π,
// increments with |ω| up to π − 1e-5, and targets y whose relative rotation is near or at π.
TYPED_TEST(Se3ManifoldTest, InvariantsHoldAtRandomPointsIncludingNearPi) {
  using ceres::HasCorrectMinusJacobianAt;
  using ceres::HasCorrectPlusJacobianAt;
  using ceres::HasCorrectRightMultiplyByPlusJacobianAt;
  using ceres::MinusPlusIsIdentityAt;
  using ceres::MinusPlusJacobianIsIdentityAt;
  using ceres::PlusMinusIsIdentityAt;
  using ceres::Vector;
  using ceres::XMinusXIsZeroAt;
  using ceres::XPlusZeroIsXAt;
  std::mt19937 rng(kSeed);
  const auto& manifold = this->manifold_;
  for (int i = 0; i < 64; ++i) {
    const Sample sample_x = random_sample(rng, i);
    const Vector x = this->ambient(sample_x);
    const Vector delta = random_delta(rng, i);
    Vector y;
    if (i % 5 == 2) {
      // Relative rotation 1e-9 short of π, and exactly π for the 12-storages. (For quaternion
      // storage at exactly π the two representatives ±q_y are equally near q_x, so which one
      // Plus(x, Minus(y, x)) returns is decided by round-off; the pose is right either way.)
      const bool exact_pi = i % 2 == 0 && TypeParam::kAmbient == 12;
      Vec6 eps;
      eps << random_vec3(rng, 3.0), (exact_pi ? kPi : kPi - 1e-9) * random_vec3(rng).normalized();
      y = this->plus(x, eps);
    } else {
      Sample sy = random_sample(rng, i + 1);
      // Quaternion storage is a double cover: Minus depends only on the poses, so
      // Plus(x, Minus(y, x)) returns the representative ±q_y nearest q_x (checked for both signs
      // in PlusOfMinusReachesThePoseWhateverTheQuaternionSign). Ceres compares ambient vectors,
      // so y is given as that representative.
      if (quat_multiply(sy.q, quat_conjugate(sample_x.q))[0] < 0) sy.q = -sy.q;
      y = this->ambient(sy);
    }
    EXPECT_THAT_MANIFOLD_INVARIANTS_HOLD(manifold, x, delta, y, kInvariantsTolerance);
    ASSERT_FALSE(this->HasFailure())
        << "trial " << i << "\nx = " << str(x) << "\ndelta = " << str(delta) << "\ny = " << str(y);
  }
}

// Plus is the group product it documents: e^ε·x, x·e^ε or the decoupled update, for large ε.
TYPED_TEST(Se3ManifoldTest, PlusMatchesGroupProduct) {
  constexpr Storage St = TypeParam::kStorage;
  constexpr UpdateSide S = TypeParam::kSide;
  std::mt19937 rng(kSeed);
  for (int i = 0; i < 200; ++i) {
    const Sample s = random_sample(rng, i);
    const auto x = this->ambient(s);
    Vec6 eps;
    eps << random_vec3(rng, 5.0), random_vec3(rng, 2.5);
    const PoseMat expected = reference_plus_pose<St, S, double>(to_pose<St>(x), eps);
    const PoseMat actual = to_pose<St>(this->plus(x, eps));
    ASSERT_LT(relative_error(actual, expected), 1e-13)
        << "x = " << str(x) << "\neps = " << str(eps) << "\nexpected\n"
        << expected << "\nactual\n"
        << actual;
  }
}

TYPED_TEST(Se3ManifoldTest, PlusOfZeroIsExactlyTheInput) {
  std::mt19937 rng(kSeed);
  for (int i = 0; i < 50; ++i) {
    const auto x = this->ambient(random_sample(rng, i));
    ASSERT_LT((this->plus(x, Vec6::Zero()) - x).cwiseAbs().maxCoeff(), 1e-15) << str(x);
  }
}

// Two oracles: central differences of Plus itself, and Jets through the reference update.
TYPED_TEST(Se3ManifoldTest, PlusJacobianMatchesCentralDifferencesAndJets) {
  constexpr int N = TypeParam::kAmbient;
  constexpr Storage St = TypeParam::kStorage;
  constexpr UpdateSide S = TypeParam::kSide;
  std::mt19937 rng(kSeed);
  for (int i = 0; i < 50; ++i) {
    const Sample s = random_sample(rng, i);
    const auto x = this->ambient(s);
    const Eigen::Matrix<double, N, 6> J_x_eps = this->plus_jacobian(x);
    const auto plus = [&](const Vec6& e) { return this->plus(x, e); };
    const auto reference = [&](const auto& e) {
      using T = typename std::decay_t<decltype(e)>::Scalar;
      return reference_plus_ambient<St, S, T>(s.q, s.t, e);
    };
    ASSERT_TRUE(
        testing::matches_both_oracles(J_x_eps, plus, reference, Vec6(Vec6::Zero()), 1e-8, 1e-14))
        << "x = " << str(x);
  }
}

// MinusJacobian = D_1 Minus(x, x) in every ambient direction (also off the manifold), and it is
// the Moore-Penrose pseudo-inverse (JᵀJ)⁻¹Jᵀ of PlusJacobian.
TYPED_TEST(Se3ManifoldTest, MinusJacobianMatchesCentralDifferencesAndIsPseudoInverse) {
  constexpr int N = TypeParam::kAmbient;
  using Ambient = typename TypeParam::Ambient;
  std::mt19937 rng(kSeed);
  for (int i = 0; i < 50; ++i) {
    const Ambient x = this->ambient(random_sample(rng, i));
    const Eigen::Matrix<double, 6, N> J_eps_y = this->minus_jacobian(x);
    const auto J_numeric =
        central_diff<6, N>([&](const Ambient& y) { return this->minus(y, x); }, x);
    const Eigen::Matrix<double, N, 6> J_x_eps = this->plus_jacobian(x);
    const Eigen::Matrix<double, 6, N> pinv =
        (J_x_eps.transpose() * J_x_eps).inverse() * J_x_eps.transpose();
    ASSERT_LT(relative_error(J_eps_y, J_numeric), 1e-8) << "x = " << str(x) << "\nJ\n"
                                                        << J_eps_y << "\nnumeric\n"
                                                        << J_numeric;
    ASSERT_LT(relative_error(J_eps_y, pinv), 1e-12) << "x = " << str(x) << "\nJ\n"
                                                    << J_eps_y << "\npinv\n"
                                                    << pinv;
    ASSERT_LT(relative_error(J_eps_y * J_x_eps, Mat6::Identity()), 1e-14) << str(x);
  }
}

// Minus is exact, not first-order: it recovers large increments (|ω| up to 3) to round-off.
TYPED_TEST(Se3ManifoldTest, MinusRecoversLargeIncrementsExactly) {
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> u(0.0, 3.0);
  for (int i = 0; i < 200; ++i) {
    const auto x = this->ambient(random_sample(rng, i));
    Vec6 eps;
    eps << random_vec3(rng, 5.0), u(rng) * random_vec3(rng).normalized();
    const Vec6 recovered = this->minus(this->plus(x, eps), x);
    ASSERT_LT((recovered - eps).norm(), 1e-11 * std::max(1.0, eps.norm()))
        << "x = " << str(x) << "\neps = " << str(eps) << "\nrecovered = " << str(recovered);
  }
}

// Minus is a function of the poses: flipping the sign of a stored quaternion does not change it,
// and Plus(x, Minus(y, x)) is the pose of y (for quaternions: ±q_y, the one nearest q_x).
TYPED_TEST(Se3ManifoldTest, PlusOfMinusReachesThePoseWhateverTheQuaternionSign) {
  constexpr Storage St = TypeParam::kStorage;
  std::mt19937 rng(kSeed);
  for (int i = 0; i < 200; ++i) {
    const auto x = this->ambient(random_sample(rng, i));
    Sample sy = random_sample(rng, i + 7);
    const auto y = this->ambient(sy);
    sy.q = -sy.q;
    const auto y_flipped = this->ambient(sy);
    const Vec6 eps = this->minus(y, x);
    ASSERT_LT((this->minus(y_flipped, x) - eps).norm(), 1e-12 * std::max(1.0, eps.norm()))
        << "x = " << str(x) << "\ny = " << str(y);
    const PoseMat reached = to_pose<St>(this->plus(x, eps));
    ASSERT_LT(relative_error(reached, to_pose<St>(y)), 1e-12)
        << "x = " << str(x) << "\ny = " << str(y) << "\nreached\n"
        << reached;
  }
}

// The direct implementation equals ambient_matrix · PlusJacobian for any number of rows.
TYPED_TEST(Se3ManifoldTest, RightMultiplyByPlusJacobianMatchesDenseProduct) {
  constexpr int N = TypeParam::kAmbient;
  using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  std::mt19937 rng(kSeed);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int i = 0; i < 20; ++i) {
    const auto x = this->ambient(random_sample(rng, i));
    const Eigen::Matrix<double, N, 6> J_x_eps = this->plus_jacobian(x);
    for (int rows = 0; rows <= 9; ++rows) {
      RowMatrix ambient_matrix(rows, N);
      for (int k = 0; k < ambient_matrix.size(); ++k) ambient_matrix.data()[k] = n(rng);
      RowMatrix tangent_matrix = RowMatrix::Constant(rows, 6, std::nan(""));
      ASSERT_TRUE(this->manifold_.RightMultiplyByPlusJacobian(x.data(), rows, ambient_matrix.data(),
                                                              tangent_matrix.data()));
      const RowMatrix expected = ambient_matrix * J_x_eps;
      if (rows == 0) continue;
      ASSERT_LT(relative_error(tangent_matrix, expected), 1e-14) << "x = " << str(x);
    }
  }
}

// 10⁶ random small updates per storage (5·10⁵ through each side): RᵀR = I, det R = 1 and |q| = 1
// stay within round-off. The bounds are far below the required 1e-12 and tight enough to fail
// without re-projection: the bare products e^ε·x drift to ~7e-14 (R) and ~3e-14 (|q|) over the
// same updates, while the projected storage stays below ~5e-15 (R, SVD round-off) and 2.2e-16
// (|q|).
TYPED_TEST(Se3ManifoldTest, PlusStaysOnManifoldOverManyUpdates) {
  constexpr Storage St = TypeParam::kStorage;
  constexpr bool kQuatStorage = St == Storage::kQuat || St == Storage::kEigenQuat;
  constexpr double kBound = kQuatStorage ? 1e-15 : 1e-14;
  constexpr int kUpdates = 500000;
  std::mt19937 rng(kSeed);
  std::uniform_real_distribution<double> u(-0.1, 0.1);
  auto x = this->ambient(random_sample(rng, 3));
  auto deviation = [&](const auto& a) {
    if constexpr (kQuatStorage) {
      return std::abs(a.template tail<4>().norm() - 1.0);
    } else {
      const Mat3 R = unvec(Vec12(a)).template leftCols<3>();
      return (R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff() +
             std::abs(R.determinant() - 1.0);
    }
  };
  Vec6 eps;
  decltype(x) next;
  for (int k = 0; k < kUpdates; ++k) {
    for (int j = 0; j < 6; ++j) eps[j] = u(rng);
    this->manifold_.Plus(x.data(), eps.data(), next.data());
    x = next;
    if (k % 1000 == 0) {
      ASSERT_LT(deviation(x), kBound) << "after " << k << " updates: " << str(x);
    }
  }
  EXPECT_LT(deviation(x), kBound) << str(x);
}

TYPED_TEST(Se3ManifoldTest, NonFiniteIncrementIsReportedAsFailure) {
  const auto x = this->ambient(Sample{Quat(1, 0, 0, 0), Vec3(1, 2, 3)});
  Vec6 eps = Vec6::Zero();
  eps[4] = std::nan("");
  typename TypeParam::Ambient out;
  EXPECT_FALSE(this->manifold_.Plus(x.data(), eps.data(), out.data()));
}

// ---------------------------------------------------------------------------------------------

// log(y·x⁻¹) = log(x·(x⁻¹·y)·x⁻¹) = Ad_x·log(x⁻¹·y): the left and right tangent vectors of the
// same step differ by the adjoint, not by a sign (cf. the remark after [Blanco10, (10.8)]).
// Off the unit sphere (|q| = s, as a user's unnormalized start can be): Plus and Minus normalize
// q, so PlusJacobian and MinusJacobian are the derivatives of those normalized maps. Two oracles:
// central differences at the scaled point, and the Jacobians at the unit point, which scaling q
// by s leaves unchanged (PlusJacobian) or divides by s in the quaternion columns (MinusJacobian).
template <class C>
class Se3QuatManifoldOffSphereTest : public Se3ManifoldTest<C> {};

using QuatCases =
    ::testing::Types<Case<SE3QuatManifold, Storage::kQuat, UpdateSide::kLeft>,
                     Case<SE3QuatRightManifold, Storage::kQuat, UpdateSide::kRight>,
                     Case<SE3EigenQuatManifold, Storage::kEigenQuat, UpdateSide::kLeft>,
                     Case<SE3EigenQuatRightManifold, Storage::kEigenQuat, UpdateSide::kRight>>;
TYPED_TEST_SUITE(Se3QuatManifoldOffSphereTest, QuatCases, CaseNames);

TYPED_TEST(Se3QuatManifoldOffSphereTest, JacobiansAreThoseOfTheNormalizingPlusAndMinus) {
  constexpr int N = TypeParam::kAmbient;
  using Ambient = typename TypeParam::Ambient;
  std::mt19937 rng(kSeed);
  for (int i = 0; i < 30; ++i) {
    const Sample s = random_sample(rng, i);
    const Ambient x_unit = this->ambient(s);
    for (const double scale : {0.5, 2.0, 7.0}) {
      Ambient x = x_unit;
      x.template tail<4>() *= scale;  // the quaternion is the last four in both layouts
      const Eigen::Matrix<double, N, 6> J_x_eps = this->plus_jacobian(x);
      const auto J_plus_numeric =
          central_diff<N, 6>([&](const Vec6& e) { return this->plus(x, e); }, Vec6(Vec6::Zero()));
      ASSERT_LT(relative_error(J_x_eps, J_plus_numeric), 1e-8) << "x = " << str(x) << "\nJ\n"
                                                               << J_x_eps << "\nnumeric\n"
                                                               << J_plus_numeric;
      ASSERT_LT(relative_error(J_x_eps, this->plus_jacobian(x_unit)), 1e-15) << str(x);

      const Eigen::Matrix<double, 6, N> J_eps_y = this->minus_jacobian(x);
      const auto J_minus_numeric =
          central_diff<6, N>([&](const Ambient& y) { return this->minus(y, x); }, x);
      ASSERT_LT(relative_error(J_eps_y, J_minus_numeric), 1e-8) << "x = " << str(x) << "\nJ\n"
                                                                << J_eps_y << "\nnumeric\n"
                                                                << J_minus_numeric;
      Eigen::Matrix<double, 6, N> J_eps_y_from_unit = this->minus_jacobian(x_unit);
      J_eps_y_from_unit.template rightCols<4>() /= scale;
      ASSERT_LT(relative_error(J_eps_y, J_eps_y_from_unit), 1e-15) << str(x);

      Eigen::Matrix<double, 2, N, Eigen::RowMajor> ambient_matrix;
      ambient_matrix.setRandom();
      Eigen::Matrix<double, 2, 6, Eigen::RowMajor> tangent_matrix;
      ASSERT_TRUE(this->manifold_.RightMultiplyByPlusJacobian(x.data(), 2, ambient_matrix.data(),
                                                              tangent_matrix.data()));
      ASSERT_LT(relative_error(tangent_matrix, ambient_matrix * J_x_eps), 1e-14) << str(x);
    }
  }
}

TEST(Se3Manifold, LeftAndRightMinusAreRelatedByTheAdjoint) {
  std::mt19937 rng(kSeed);
  const SE3Manifold left;
  const SE3RightManifold right;
  for (int i = 0; i < 100; ++i) {
    const Sample sx = random_sample(rng, i);
    PoseMat mx;
    mx << quat_to_rotation(sx.q), sx.t;
    Vec6 eps_right;
    eps_right << random_vec3(rng, 2.0), random_vec3(rng, 1.5);
    const Vec12 x = vec(mx);
    Vec12 y;
    ASSERT_TRUE(right.Plus(x.data(), eps_right.data(), y.data()));
    Vec6 eps_left;
    ASSERT_TRUE(left.Minus(y.data(), x.data(), eps_left.data()));
    ASSERT_LT((eps_left - se3_adjoint(mx) * eps_right).norm(), 1e-11 * eps_left.norm())
        << "x = " << str(x) << "\neps_right = " << str(eps_right);
    // The left step that reaches the same y is not −eps_right (unless Ad_x = −I, never).
    ASSERT_GT((eps_left + eps_right).norm(), 1e-3);
  }
}

// The Eigen layout stores Eigen::Quaterniond::coeffs() = [qx qy qz qw] after the translation,
// and updates exactly like the [x y z qr qx qy qz] layout.
TEST(Se3Manifold, EigenQuatLayoutMatchesEigenQuaternionAndScalarFirstLayout) {
  std::mt19937 rng(kSeed);
  const SE3EigenQuatManifold eigen_manifold;
  const SE3QuatManifold quat_manifold;
  for (int i = 0; i < 100; ++i) {
    const Sample s = random_sample(rng, i);
    const Vec7 x_eigen = to_ambient<Storage::kEigenQuat, double>(s.q, s.t);
    const Vec7 x_quat = to_ambient<Storage::kQuat, double>(s.q, s.t);
    Vec6 eps;
    eps << random_vec3(rng, 3.0), random_vec3(rng, 1.5);
    Vec7 y_eigen, y_quat;
    ASSERT_TRUE(eigen_manifold.Plus(x_eigen.data(), eps.data(), y_eigen.data()));
    ASSERT_TRUE(quat_manifold.Plus(x_quat.data(), eps.data(), y_quat.data()));
    const Eigen::Map<const Eigen::Quaterniond> q_eigen(y_eigen.data() + 3);
    const Eigen::Map<const Eigen::Vector3d> t_eigen(y_eigen.data());
    PoseMat expected;
    expected << quat_to_rotation(Quat(y_quat.tail<4>())), y_quat.head<3>();
    PoseMat actual;
    actual << q_eigen.toRotationMatrix(), t_eigen;
    ASSERT_LT(relative_error(actual, expected), 1e-14) << str(x_eigen);
    ASSERT_LT(std::abs(q_eigen.w() - y_quat[3]), 1e-15) << "same sign, same numbers";
  }
}

TEST(Se3Manifold, MakeSe3ManifoldReturnsTheRequestedStorageAndSide) {
  std::mt19937 rng(kSeed);
  const Sample s = random_sample(rng, 7);
  Vec6 eps;
  eps << 0.3, -0.2, 0.5, 0.4, -0.7, 0.2;
  struct Expected {
    const char* storage;
    UpdateSide side;
    std::unique_ptr<ceres::Manifold> direct;
    Eigen::VectorXd x;
  };
  const Vec12 x12 = to_ambient<Storage::kMatrix, double>(s.q, s.t);
  const Vec7 x7 = to_ambient<Storage::kQuat, double>(s.q, s.t);
  const Vec7 x7e = to_ambient<Storage::kEigenQuat, double>(s.q, s.t);
  Expected cases[] = {
      {"matrix", UpdateSide::kLeft, std::make_unique<SE3Manifold>(), x12},
      {"matrix", UpdateSide::kRight, std::make_unique<SE3RightManifold>(), x12},
      {"quat", UpdateSide::kLeft, std::make_unique<SE3QuatManifold>(), x7},
      {"quat", UpdateSide::kRight, std::make_unique<SE3QuatRightManifold>(), x7},
      {"eigen_quat", UpdateSide::kLeft, std::make_unique<SE3EigenQuatManifold>(), x7e},
      {"eigen_quat", UpdateSide::kRight, std::make_unique<SE3EigenQuatRightManifold>(), x7e},
      {"decoupled", UpdateSide::kLeft, std::make_unique<SE3DecoupledManifold>(), x12},
      {"decoupled", UpdateSide::kRight, std::make_unique<SE3DecoupledRightManifold>(), x12},
  };
  for (const Expected& c : cases) {
    const std::unique_ptr<ceres::Manifold> made = make_se3_manifold(c.storage, c.side);
    ASSERT_NE(made, nullptr);
    ASSERT_EQ(made->AmbientSize(), c.direct->AmbientSize()) << c.storage;
    ASSERT_EQ(typeid(*made), typeid(*c.direct)) << c.storage;
    Eigen::VectorXd a(c.x.size()), b(c.x.size());
    ASSERT_TRUE(made->Plus(c.x.data(), eps.data(), a.data()));
    ASSERT_TRUE(c.direct->Plus(c.x.data(), eps.data(), b.data()));
    EXPECT_EQ(a, b) << c.storage;
  }
  // Left and right really differ.
  Vec12 left_out, right_out;
  make_se3_manifold("matrix", UpdateSide::kLeft)->Plus(x12.data(), eps.data(), left_out.data());
  make_se3_manifold("matrix", UpdateSide::kRight)->Plus(x12.data(), eps.data(), right_out.data());
  EXPECT_GT((left_out - right_out).norm(), 1e-3);
}

TEST(Se3Manifold, MakeSe3ManifoldRejectsUnknownStorage) {
  try {
    make_se3_manifold("ypr", UpdateSide::kLeft);
    FAIL() << "expected InvalidValueError";
  } catch (const InvalidValueError& e) {
    const std::string message = e.what();
    EXPECT_THAT(message, ::testing::HasSubstr("ypr"));
    EXPECT_THAT(message, ::testing::HasSubstr("matrix, quat, eigen_quat, decoupled"));
  }
}

}  // namespace
}  // namespace se3ba::testing
