// The orientation in which the mesh is most axis-aligned: maximum of the cubic (L4) energy
// sum_f a_f |R n_f|_4^4, which is sum a_f on an exact polycube in any of its 24 symmetric
// frames and smaller in every other one.
#include "proposal/proposal_internal.h"

#include <Eigen/Geometry>

#include <array>
#include <random>
#include <unordered_map>

namespace polycube::proposal {

namespace {

constexpr int kSamples = 1000;     // random starts over SO(3) (1/24 of it is distinct)
constexpr int kRefineStarts = 8;   // best starts refined by coordinate search
constexpr int kBins = 24;          // per coordinate of the normal histogram

// Normals binned on a grid so that the search costs O(bins), not O(#F): area-weighted mean
// unit normal and total area per occupied cell.
struct Normals {
  std::vector<Eigen::Vector3d> n;
  std::vector<double> w;
};

Normals bin_normals(const RowMatrixX3d& A) {
  std::unordered_map<int, int> cell_of;
  Normals b;
  std::vector<Eigen::Vector3d> sum;
  for (int f = 0; f < A.rows(); ++f) {
    const double a = A.row(f).norm();
    if (a <= 0) continue;
    const Eigen::Vector3d n = A.row(f).transpose() / a;
    int key = 0;
    for (int i = 0; i < 3; ++i)
      key = key * kBins + std::min(kBins - 1, int((n[i] + 1.0) * 0.5 * kBins));
    auto [it, added] = cell_of.emplace(key, int(sum.size()));
    if (added) sum.emplace_back(Eigen::Vector3d::Zero()), b.w.push_back(0.0);
    sum[it->second] += a * n;
    b.w[it->second] += a;
  }
  for (const Eigen::Vector3d& s : sum) b.n.push_back(s.normalized());
  return b;
}

double energy(const Normals& b, const Eigen::Matrix3d& R) {
  double e = 0;
  for (size_t i = 0; i < b.n.size(); ++i) {
    const Eigen::Vector3d m = R * b.n[i];
    e += b.w[i] * m.array().square().square().sum();
  }
  return e;
}

// Coordinate search over small rotations about the axes, step halved when nothing improves.
Eigen::Matrix3d refine(const Normals& b, Eigen::Matrix3d R, double& best) {
  best = energy(b, R);
  for (double step = 0.1; step > 1e-9;) {
    bool improved = false;
    for (int axis = 0; axis < 3; ++axis)
      for (double s : {step, -step}) {
        const Eigen::Matrix3d Q =
            Eigen::AngleAxisd(s, Eigen::Vector3d::Unit(axis)).toRotationMatrix() * R;
        const double e = energy(b, Q);
        if (e > best) best = e, R = Q, improved = true;
      }
    if (!improved) step *= 0.5;
  }
  return R;
}

// The energy has the 24 symmetries of the cube; of those frames, take the one nearest the
// mesh's own, so an already axis-aligned mesh keeps its axes and signs.
Eigen::Matrix3d closest_to_identity(const Eigen::Matrix3d& R) {
  Eigen::Matrix3d best = R;
  double best_trace = -4;
  const std::array<std::array<int, 3>, 6> perms = {{{0, 1, 2}, {0, 2, 1}, {1, 0, 2},
                                                     {1, 2, 0}, {2, 0, 1}, {2, 1, 0}}};
  for (const auto& p : perms)
    for (int signs = 0; signs < 8; ++signs) {
      Eigen::Matrix3d P = Eigen::Matrix3d::Zero();
      for (int i = 0; i < 3; ++i) P(i, p[i]) = (signs >> i) & 1 ? -1.0 : 1.0;
      if (P.determinant() < 0) continue;
      const Eigen::Matrix3d Q = P * R;
      if (Q.trace() > best_trace) best_trace = Q.trace(), best = Q;
    }
  return best;
}

}  // namespace

Eigen::Matrix3d most_axis_aligned_rotation(const RowMatrixX3d& area_vectors) {
  const Normals b = bin_normals(area_vectors);
  std::mt19937_64 rng(7);  // fixed: the proposal is deterministic
  std::normal_distribution<double> gauss;
  std::vector<std::pair<double, Eigen::Matrix3d>> starts;
  starts.emplace_back(energy(b, Eigen::Matrix3d::Identity()), Eigen::Matrix3d::Identity());
  for (int i = 0; i < kSamples; ++i) {
    // A normalized Gaussian 4-vector is a uniform random rotation.
    Eigen::Quaterniond q(gauss(rng), gauss(rng), gauss(rng), gauss(rng));
    const Eigen::Matrix3d R = q.normalized().toRotationMatrix();
    starts.emplace_back(energy(b, R), R);
  }
  std::partial_sort(starts.begin(), starts.begin() + kRefineStarts, starts.end(),
                    [](const auto& x, const auto& y) { return x.first > y.first; });
  Eigen::Matrix3d best_R = Eigen::Matrix3d::Identity();
  double best_e = -1;
  for (int i = 0; i < kRefineStarts; ++i) {
    double e = 0;
    const Eigen::Matrix3d R = refine(b, starts[i].second, e);
    if (e > best_e) best_e = e, best_R = R;
  }
  return closest_to_identity(best_R);
}

}  // namespace polycube::proposal
