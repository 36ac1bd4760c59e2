#include "pamc/core/handeye/ClosedFormSolvers.h"

#include "pamc/core/Errors.h"
#include "pamc/core/Pamc.h"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <Eigen/SVD>

#include <cmath>
#include <string>

namespace pamc::core::handeye {
namespace {

using Eigen::Matrix3d;
using Eigen::Matrix4d;
using Eigen::Vector3d;
using Eigen::Vector4d;

constexpr double kPi = 3.14159265358979323846;
// Quaternion solvers need q and -q told apart: beyond this angle the scalar part is too close to
// zero for its sign to be trusted, so such pairs are left out of Horaud and Daniilidis.
constexpr double kMaxQuaternionPairRotation = 175.0 * kPi / 180.0;

Matrix3d skew(const Vector3d& v) {
  Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

void requireSamples(std::span<const Sample> samples, const char* solver) {
  if (samples.size() < 3)
    throw InputError(std::string(solver) + " needs at least 3 samples, got " +
                     std::to_string(samples.size()));
}

std::vector<RelativeMotion> usablePairs(std::span<const Sample> samples, const char* solver,
                                        double max_rotation = kPi + 1.0) {
  std::vector<RelativeMotion> pairs;
  for (const RelativeMotion& m : allPairMotions(samples))
    if (rotationAngle(m.A.linear()) <= max_rotation) pairs.push_back(m);
  if (pairs.size() < 2)
    throw UnobservableError(std::string(solver) +
                            ": fewer than two pairs of postures rotate the flange by more than "
                            "0.5 degree; rotate about at least two axes by at least 30 degrees");
  return pairs;
}

// (R_A - I) t_X = R_X t_B - t_A over all pairs, by least squares. With an inexact R_X the
// equation of a pair and of its reverse differ, so both directions enter: the answer must not
// depend on the order of the samples.
Vector3d mountTranslation(const std::vector<RelativeMotion>& pairs, const Matrix3d& R_X) {
  Matrix3d N = Matrix3d::Zero();
  Vector3d rhs = Vector3d::Zero();
  const auto add = [&](const Pose& A, const Pose& B) {
    const Matrix3d C = A.linear() - Matrix3d::Identity();
    N += C.transpose() * C;
    rhs += C.transpose() * (R_X * B.translation() - A.translation());
  };
  for (const RelativeMotion& m : pairs) {
    add(m.A, m.B);
    add(m.A.inverse(), m.B.inverse());
  }
  return N.ldlt().solve(rhs);
}

HandEyeEstimate fromMount(std::span<const Sample> samples, const Matrix3d& R_FM,
                          const Vector3d& t_FM) {
  HandEyeEstimate e;
  e.X_FM = makePose(R_FM, t_FM);
  e.X_WB = baseFromMount(samples, e.X_FM);
  return e;
}

// Left and right multiplication matrices of a quaternion, coefficients ordered (w, x, y, z):
// q * p = left(q) p = right(p) q.
Matrix4d left(const Eigen::Quaterniond& q) {
  Matrix4d L;
  L << q.w(), -q.x(), -q.y(), -q.z(),
       q.x(), q.w(), -q.z(), q.y(),
       q.y(), q.z(), q.w(), -q.x(),
       q.z(), -q.y(), q.x(), q.w();
  return L;
}
Matrix4d right(const Eigen::Quaterniond& q) {
  Matrix4d R;
  R << q.w(), -q.x(), -q.y(), -q.z(),
       q.x(), q.w(), q.z(), -q.y(),
       q.y(), -q.z(), q.w(), q.x(),
       q.z(), q.y(), -q.x(), q.w();
  return R;
}

Eigen::Quaterniond fromWxyz(const Vector4d& v) { return Eigen::Quaterniond(v(0), v(1), v(2), v(3)); }

// vec(M) column-major, and the Kronecker product of two 3x3 matrices.
Eigen::Matrix<double, 9, 9> kron(const Matrix3d& P, const Matrix3d& Q) {
  Eigen::Matrix<double, 9, 9> K;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) K.block<3, 3>(3 * r, 3 * c) = P(r, c) * Q;
  return K;
}

Matrix3d unvec(const Eigen::Matrix<double, 9, 1>& v) {
  return Eigen::Map<const Matrix3d>(v.data());
}

// A 3x3 block recovered up to scale (and sign) from a null space, as the nearest rotation.
double rotationScale(const Matrix3d& V) {
  const double det = V.determinant();
  return (det < 0.0 ? -1.0 : 1.0) / std::cbrt(std::abs(det));
}

// Both translations of X_WM_i * X_MF = X_WB * X_BF_i given both rotations:
// R_WMi t_MF - t_WB = R_WB t_BFi - t_WMi, by least squares.
HandEyeEstimate directTranslations(std::span<const Sample> samples, const Matrix3d& R_MF,
                                   const Matrix3d& R_WB) {
  Eigen::Matrix<double, 6, 6> N = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> rhs = Eigen::Matrix<double, 6, 1>::Zero();
  for (const Sample& s : samples) {
    Eigen::Matrix<double, 3, 6> C;
    C << s.X_WM.linear(), -Matrix3d::Identity();
    N += C.transpose() * C;
    rhs += C.transpose() * (R_WB * s.X_BF.translation() - s.X_WM.translation());
  }
  const Eigen::Matrix<double, 6, 1> t = N.ldlt().solve(rhs);
  HandEyeEstimate e;
  e.X_FM = makePose(R_MF, t.head<3>()).inverse();
  e.X_WB = makePose(R_WB, t.tail<3>());
  return e;
}

}  // namespace

std::vector<RelativeMotion> allPairMotions(std::span<const Sample> samples) {
  std::vector<RelativeMotion> pairs;
  pairs.reserve(samples.size() * (samples.size() - 1) / 2);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const Pose X_FiB = samples[i].X_BF.inverse();
    const Pose X_MiW = samples[i].X_WM.inverse();
    for (std::size_t j = i + 1; j < samples.size(); ++j) {
      RelativeMotion m{X_FiB * samples[j].X_BF, X_MiW * samples[j].X_WM};
      if (rotationAngle(m.A.linear()) >= kMinPairRotation) pairs.push_back(m);
    }
  }
  return pairs;
}

Pose baseFromMount(std::span<const Sample> samples, const Pose& X_FM) {
  std::vector<Pose> each;
  each.reserve(samples.size());
  for (const Sample& s : samples) each.push_back(baseFromCrbm(s.X_WM, s.X_BF, X_FM));
  return poseMean(each);
}

HandEyeEstimate solveTsaiLenz(std::span<const Sample> samples) {
  requireSamples(samples, "tsai-lenz");
  const std::vector<RelativeMotion> pairs = usablePairs(samples, "tsai-lenz");
  // Modified Rodrigues vectors P = 2 sin(theta/2) axis; skew(P_A + P_B) P' = P_B - P_A, where
  // P' = tan(theta_X / 2) axis_X.
  const auto rodrigues = [](const Matrix3d& R) {
    const Eigen::Quaterniond q = quaternionOf(R);
    return Vector3d(2.0 * q.vec());
  };
  Matrix3d N = Matrix3d::Zero();
  Vector3d rhs = Vector3d::Zero();
  for (const RelativeMotion& m : pairs) {
    const Vector3d Pa = rodrigues(m.A.linear()), Pb = rodrigues(m.B.linear());
    const Matrix3d S = skew(Pa + Pb);
    N += S.transpose() * S;
    rhs += S.transpose() * (Pb - Pa);
  }
  const Vector3d P_prime = N.ldlt().solve(rhs);
  const double tan_half = P_prime.norm();
  const Matrix3d R_X = tan_half < 1e-15 ? Matrix3d::Identity()
                                        : Eigen::AngleAxisd(2.0 * std::atan(tan_half), P_prime / tan_half)
                                              .toRotationMatrix();
  return fromMount(samples, R_X, mountTranslation(pairs, R_X));
}

HandEyeEstimate solveParkMartin(std::span<const Sample> samples) {
  requireSamples(samples, "park-martin");
  const std::vector<RelativeMotion> pairs = usablePairs(samples, "park-martin");
  // M = sum beta alpha^T with alpha = log R_A, beta = log R_B; R_X = (M^T M)^(-1/2) M^T, which is
  // the orthogonal polar factor of M^T (computed by the SVD so a rank-2 M still yields a rotation).
  Matrix3d Mt = Matrix3d::Zero();
  for (const RelativeMotion& m : pairs)
    Mt += logSO3(m.A.linear()) * logSO3(m.B.linear()).transpose();
  const Matrix3d R_X = nearestRotation(Mt);
  return fromMount(samples, R_X, mountTranslation(pairs, R_X));
}

HandEyeEstimate solveHoraud(std::span<const Sample> samples) {
  requireSamples(samples, "horaud");
  const std::vector<RelativeMotion> pairs = usablePairs(samples, "horaud", kMaxQuaternionPairRotation);
  // q_A * q_X = q_X * q_B  <=>  (left(q_A) - right(q_B)) q_X = 0.
  Matrix4d N = Matrix4d::Zero();
  for (const RelativeMotion& m : pairs) {
    const Matrix4d C = left(quaternionOf(m.A.linear())) - right(quaternionOf(m.B.linear()));
    N += C.transpose() * C;
  }
  const Eigen::SelfAdjointEigenSolver<Matrix4d> eig(N);
  const Matrix3d R_X = fromWxyz(eig.eigenvectors().col(0)).normalized().toRotationMatrix();
  return fromMount(samples, R_X, mountTranslation(pairs, R_X));
}

HandEyeEstimate solveDaniilidis(std::span<const Sample> samples) {
  requireSamples(samples, "daniilidis");
  const std::vector<RelativeMotion> pairs =
      usablePairs(samples, "daniilidis", kMaxQuaternionPairRotation);
  // Translations in units of a characteristic length so that the real and dual parts of the
  // constraints weigh alike; the answer is scaled back at the end.
  double length2 = 0.0;
  for (const RelativeMotion& m : pairs) length2 += m.A.translation().squaredNorm() + m.B.translation().squaredNorm();
  const double length = std::max(1e-9, std::sqrt(length2 / (2.0 * static_cast<double>(pairs.size()))));

  // Per pair: [ S(a, b)  0 ; S(a', b')  S(a, b) ] (q; q') = 0 with S(a, b) = [a - b, [a + b]x]
  // acting on (w, x, y, z), a, b the unit quaternions and a', b' = 0.5 t q the dual parts.
  Eigen::Matrix<double, 8, 8> N = Eigen::Matrix<double, 8, 8>::Zero();
  for (const RelativeMotion& m : pairs) {
    const Eigen::Quaterniond a = quaternionOf(m.A.linear()), b = quaternionOf(m.B.linear());
    const Eigen::Quaterniond ta(0.0, m.A.translation().x() / length, m.A.translation().y() / length,
                                m.A.translation().z() / length);
    const Eigen::Quaterniond tb(0.0, m.B.translation().x() / length, m.B.translation().y() / length,
                                m.B.translation().z() / length);
    Eigen::Quaterniond ad = ta * a, bd = tb * b;
    ad.coeffs() *= 0.5;
    bd.coeffs() *= 0.5;
    const auto S = [](const Vector3d& u, const Vector3d& v) {
      Eigen::Matrix<double, 3, 4> s;
      s << u - v, skew(u + v);
      return s;
    };
    Eigen::Matrix<double, 6, 8> T = Eigen::Matrix<double, 6, 8>::Zero();
    T.block<3, 4>(0, 0) = S(a.vec(), b.vec());
    T.block<3, 4>(3, 0) = S(ad.vec(), bd.vec());
    T.block<3, 4>(3, 4) = S(a.vec(), b.vec());
    N += T.transpose() * T;
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 8, 8>> eig(N);
  const Vector4d u1 = eig.eigenvectors().col(0).head<4>(), v1 = eig.eigenvectors().col(0).tail<4>();
  const Vector4d u2 = eig.eigenvectors().col(1).head<4>(), v2 = eig.eigenvectors().col(1).tail<4>();
  // (l1 v7 + l2 v8) with |q| = 1 and q . q' = 0: s = l1 / l2 solves
  // s^2 u1.v1 + s (u1.v2 + u2.v1) + u2.v2 = 0; take the root that maximises |q|^2.
  const double qa = u1.dot(v1), qb = u1.dot(v2) + u2.dot(v1), qc = u2.dot(v2);
  const auto norm2 = [&](double s) { return s * s * u1.dot(u1) + 2.0 * s * u1.dot(u2) + u2.dot(u2); };
  double l1 = 0.0, l2 = 0.0;
  if (std::abs(qa) < 1e-12 * (std::abs(qb) + std::abs(qc) + 1e-300)) {
    // Linear case: the first vector alone, or s = -qc / qb.
    if (std::abs(qb) < 1e-300) {
      l1 = 1.0 / u1.norm();
    } else {
      const double s = -qc / qb;
      l2 = 1.0 / std::sqrt(norm2(s));
      l1 = s * l2;
    }
  } else {
    const double disc = std::sqrt(std::max(0.0, qb * qb - 4.0 * qa * qc));
    const double s1 = (-qb + disc) / (2.0 * qa), s2 = (-qb - disc) / (2.0 * qa);
    const double s = norm2(s1) > norm2(s2) ? s1 : s2;
    l2 = 1.0 / std::sqrt(norm2(s));
    l1 = s * l2;
  }
  const Vector4d q = l1 * u1 + l2 * u2, qd = l1 * v1 + l2 * v2;
  const Eigen::Quaterniond real = fromWxyz(q), dual = fromWxyz(qd);
  // t = 2 q' q*.
  const Eigen::Quaterniond t = dual * real.conjugate();
  const Matrix3d R_X = real.normalized().toRotationMatrix();
  return fromMount(samples, R_X, 2.0 * length * t.vec() / real.squaredNorm());
}

HandEyeEstimate solveShah(std::span<const Sample> samples) {
  requireSamples(samples, "shah");
  // R_WMi R_MF R_BFi^T = R_WB  <=>  (R_BFi (x) R_WMi) vec(R_MF) = vec(R_WB): the best pair is
  // the leading singular pair of sum_i R_BFi (x) R_WMi.
  Eigen::Matrix<double, 9, 9> K = Eigen::Matrix<double, 9, 9>::Zero();
  for (const Sample& s : samples) K += kron(s.X_BF.linear(), s.X_WM.linear());
  const Eigen::JacobiSVD<Eigen::Matrix<double, 9, 9>> svd(K, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Matrix3d V_MF = unvec(svd.matrixV().col(0));
  const Matrix3d V_WB = unvec(svd.matrixU().col(0));
  const double scale = rotationScale(V_MF);
  return directTranslations(samples, nearestRotation(scale * V_MF), nearestRotation(scale * V_WB));
}

HandEyeEstimate solveLi(std::span<const Sample> samples) {
  requireSamples(samples, "li");
  double length2 = 0.0;
  for (const Sample& s : samples) length2 += s.X_WM.translation().squaredNorm() + s.X_BF.translation().squaredNorm();
  const double length = std::max(1e-9, std::sqrt(length2 / (2.0 * static_cast<double>(samples.size()))));
  // Unknowns z = [vec R_MF; vec R_WB; t_MF; t_WB] (translations in units of `length`):
  //   (I (x) R_WMi) vec R_MF - (R_BFi^T (x) I) vec R_WB = 0
  //   R_WMi t_MF - (t_BFi^T (x) I) vec R_WB - t_WB = -t_WMi
  const Eigen::Index n = static_cast<Eigen::Index>(samples.size());
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(12 * n, 24);
  Eigen::VectorXd rhs = Eigen::VectorXd::Zero(12 * n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const Sample& s = samples[static_cast<std::size_t>(i)];
    const Matrix3d R_A = s.X_WM.linear(), R_B = s.X_BF.linear();
    const Vector3d t_A = s.X_WM.translation() / length, t_B = s.X_BF.translation() / length;
    C.block<9, 9>(12 * i, 0) = kron(Matrix3d::Identity(), R_A);
    C.block<9, 9>(12 * i, 9) = -kron(R_B.transpose(), Matrix3d::Identity());
    C.block<3, 3>(12 * i + 9, 18) = R_A;
    for (int k = 0; k < 3; ++k) C.block<3, 3>(12 * i + 9, 9 + 3 * k) = -t_B(k) * Matrix3d::Identity();
    C.block<3, 3>(12 * i + 9, 21) = -Matrix3d::Identity();
    rhs.segment<3>(12 * i + 9) = -t_A;
  }
  const Eigen::VectorXd z = C.colPivHouseholderQr().solve(rhs);
  const Matrix3d V_MF = unvec(z.segment<9>(0)), V_WB = unvec(z.segment<9>(9));
  const Matrix3d R_MF = nearestRotation(rotationScale(V_MF) * V_MF);
  const Matrix3d R_WB = nearestRotation(rotationScale(V_WB) * V_WB);
  return directTranslations(samples, R_MF, R_WB);
}

}  // namespace pamc::core::handeye
