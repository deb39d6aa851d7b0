#include "estimation/sliding_window/factors.hpp"

#include <algorithm>
#include <map>

#include <Eigen/Cholesky>

namespace clb::estimation::sliding_window::internal {

bool PoseManifold::Plus(const double* x, const double* delta, double* x_plus_delta) const {
  posePlus(x, delta, x_plus_delta);
  return true;
}

bool PoseManifold::PlusJacobian(const double* x, double* jacobian) const {
  Eigen::Map<Eigen::Matrix<double, 7, 6, Eigen::RowMajor>>{jacobian} = posePlusJacobian(x);
  return true;
}

bool PoseManifold::Minus(const double* y, const double* x, double* y_minus_x) const {
  const Eigen::Map<const Quat> qx(x + 3), qy(y + 3);
  Eigen::Map<Vec3>{y_minus_x} = Eigen::Map<const Vec3>(y) - Eigen::Map<const Vec3>(x);
  Eigen::Map<Vec3>{y_minus_x + 3} = logSO3((qx.conjugate() * qy).toRotationMatrix());
  return true;
}

bool PoseManifold::MinusJacobian(const double* x, double* jacobian) const {
  const Eigen::Map<const Quat> q(x + 3);
  Eigen::Map<Eigen::Matrix<double, 6, 7, Eigen::RowMajor>> J(jacobian);
  J.setZero();
  J.topLeftCorner<3, 3>().setIdentity();
  J.block<3, 4>(3, 3) = 2.0 * quaternionLeftProductVec(q.conjugate());
  return true;
}

ImuResidual::ImuResidual(const Preintegration* preint, double g) : p(preint), gravity(g) {
  const Mat15 info = p->covariance().inverse();
  sqrt_info = Eigen::LLT<Mat15>(0.5 * (info + info.transpose())).matrixL().transpose();
}

PriorCost::PriorCost(std::vector<PriorBlock> blocks, LinearPrior prior)
    : blocks_(std::move(blocks)), prior_(std::move(prior)) {
  for (const PriorBlock& b : blocks_) mutable_parameter_block_sizes()->push_back(b.ambient());
  set_num_residuals(static_cast<int>(prior_.r0.size()));
}

bool PriorCost::Evaluate(double const* const* parameters, double* residuals,
                         double** jacobians) const {
  evaluatePrior(blocks_, prior_, parameters, residuals, jacobians);
  return true;
}

MarginalResult marginalizeFactors(const std::vector<MarginalFactor>& factors,
                                  const std::vector<double*>& drop) {
  struct Column {
    double* address;
    bool pose;
    int ambient;
    bool dropped;
    int offset = 0;
    int tangent() const { return pose ? kPoseTangent : ambient; }
  };
  std::vector<Column> columns;
  std::map<const double*, std::size_t> index;  // look-up only: the order is first appearance
  for (const MarginalFactor& f : factors) {
    for (std::size_t k = 0; k < f.blocks.size(); ++k) {
      if (index.count(f.blocks[k]) > 0) continue;
      const bool dropped = std::find(drop.begin(), drop.end(), f.blocks[k]) != drop.end();
      index[f.blocks[k]] = columns.size();
      columns.push_back({f.blocks[k], f.pose[k], f.cost->parameter_block_sizes()[k], dropped});
    }
  }
  // kept columns first, in order of first appearance, then the dropped states, then the
  // dropped landmarks (one entry each, coupled only through the states)
  std::stable_partition(columns.begin(), columns.end(), [](const Column& c) { return !c.dropped; });
  std::stable_partition(columns.begin(), columns.end(),
                        [](const Column& c) { return !c.dropped || c.ambient > 1; });
  int n = 0, kept = 0, landmarks = 0;
  for (std::size_t i = 0; i < columns.size(); ++i) {
    index[columns[i].address] = i;
    columns[i].offset = n;
    n += columns[i].tangent();
    if (!columns[i].dropped) kept = n;
    if (columns[i].dropped && columns[i].ambient == 1) ++landmarks;
  }
  MarginalResult out;
  if (kept == 0) return out;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(n, n);
  Eigen::VectorXd g = Eigen::VectorXd::Zero(n);
  using RowMat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  for (const MarginalFactor& f : factors) {
    const int m = f.cost->num_residuals();
    Eigen::VectorXd r(m);
    std::vector<RowMat> J_ambient;
    std::vector<double*> jac_ptrs;
    for (std::size_t k = 0; k < f.blocks.size(); ++k)
      J_ambient.emplace_back(m, f.cost->parameter_block_sizes()[k]);
    for (RowMat& J : J_ambient) jac_ptrs.push_back(J.data());
    if (!f.cost->Evaluate(f.blocks.data(), r.data(), jac_ptrs.data())) continue;
    double w = 1.0;
    if (f.loss != nullptr) {
      double rho[3];
      f.loss->Evaluate(r.squaredNorm(), rho);
      w = std::sqrt(std::max(rho[1], 0.0));
    }
    r *= w;
    std::vector<Eigen::MatrixXd> J_tangent;
    for (std::size_t k = 0; k < f.blocks.size(); ++k) {
      const Column& c = columns[index[f.blocks[k]]];
      J_tangent.push_back(c.pose ? Eigen::MatrixXd(w * J_ambient[k] * posePlusJacobian(f.blocks[k]))
                                 : Eigen::MatrixXd(w * J_ambient[k]));
    }
    for (std::size_t a = 0; a < f.blocks.size(); ++a) {
      const Column& ca = columns[index[f.blocks[a]]];
      g.segment(ca.offset, ca.tangent()) += J_tangent[a].transpose() * r;
      for (std::size_t b = 0; b < f.blocks.size(); ++b) {
        const Column& cb = columns[index[f.blocks[b]]];
        H.block(ca.offset, cb.offset, ca.tangent(), cb.tangent()) +=
            J_tangent[a].transpose() * J_tangent[b];
      }
    }
  }
  out.prior = marginalize(H, g, kept, landmarks);
  for (const Column& c : columns) {
    if (c.dropped) continue;
    out.kept.push_back({c.address, c.pose, std::vector<double>(c.address, c.address + c.ambient)});
  }
  return out;
}

}  // namespace clb::estimation::sliding_window::internal
