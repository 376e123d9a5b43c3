#include "marginalization.h"

#include <map>
#include <unordered_set>

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "semslam/core/check.h"
#include "semslam/vio/factors.h"

namespace semslam::vio::internal {
namespace {

// One factor evaluated at the current parameter values: residual, tangent Jacobians (empty for
// constant blocks) and the same Jacobians scaled by the IRLS weight of the loss (w J), so that
// the normal equations accumulate (w J)^T J and (w J)^T r. Buffers are reused across factors.
struct Linearized {
  Eigen::VectorXd r;
  std::vector<Eigen::MatrixXd> J, wJ;
  std::vector<std::vector<double>> ambient;  // row-major m x ambient, as Ceres writes them
};

void Evaluate(const ResidualBlock& block, const MarginalizationProblem& problem, Linearized* out) {
  const ceres::CostFunction& cost = *block.cost;
  const int m = cost.num_residuals();
  const size_t n = block.parameters.size();
  SEMSLAM_CHECK_EQ(cost.parameter_block_sizes().size(), n);
  out->r.resize(m);
  out->J.resize(n);
  out->wJ.resize(n);
  out->ambient.resize(n);
  std::vector<double*> jacobians(n, nullptr);
  std::vector<const ParameterBlockInfo*> info(n);
  for (size_t i = 0; i < n; ++i) {
    const auto it = problem.blocks.find(block.parameters[i]);
    SEMSLAM_CHECK_MSG(it != problem.blocks.end(), "residual block with an unregistered parameter block");
    info[i] = &it->second;
    SEMSLAM_CHECK_EQ(info[i]->ambient, cost.parameter_block_sizes()[i]);
    if (info[i]->constant) continue;
    out->ambient[i].resize(static_cast<size_t>(m) * info[i]->ambient);
    jacobians[i] = out->ambient[i].data();
  }
  const bool ok = cost.Evaluate(block.parameters.data(), out->r.data(), jacobians.data());
  SEMSLAM_CHECK_MSG(ok, "cost function failed to evaluate at the marginalization point");
  double w = 1.0;
  if (block.loss != nullptr) {
    double rho[3];
    block.loss->Evaluate(out->r.squaredNorm(), rho);
    w = rho[1];
  }
  for (size_t i = 0; i < n; ++i) {
    if (info[i]->constant) {
      out->J[i].resize(0, 0);
      out->wJ[i].resize(0, 0);
      continue;
    }
    using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
    out->J[i] = Eigen::Map<const RowMajor>(out->ambient[i].data(), m, info[i]->ambient).leftCols(info[i]->tangent);
    if (block.loss != nullptr) {
      out->wJ[i] = w * out->J[i];
    } else {
      out->wJ[i] = out->J[i];
    }
  }
}

// Column layout of the system: the dense marginalized blocks first, then the kept ones.
struct Layout {
  std::unordered_map<const double*, int> offset;  // non-constant dense and kept blocks
  std::unordered_map<const double*, int> kept_index;
  int dense_size = 0, size = 0;
};

Layout MakeLayout(const MarginalizationProblem& problem) {
  Layout layout;
  auto add = [&](const double* p) {
    const ParameterBlockInfo& info = problem.blocks.at(p);
    if (info.constant) return;
    layout.offset[p] = layout.size;
    layout.size += info.tangent;
  };
  for (const double* p : problem.dense) add(p);
  layout.dense_size = layout.size;
  for (size_t i = 0; i < problem.kept.size(); ++i) {
    SEMSLAM_CHECK(!problem.blocks.at(problem.kept[i]).constant);
    layout.kept_index[problem.kept[i]] = static_cast<int>(i);
    add(problem.kept[i]);
  }
  return layout;
}

// The factors to linearize: those touching a marginalized block (and the previous prior), grouped
// by the marginalized point they involve (in problem.points order); `rest` has no point.
struct Selection {
  std::vector<std::vector<const ResidualBlock*>> by_point;
  std::vector<const ResidualBlock*> rest;
};

Selection SelectResiduals(const std::vector<ResidualBlock>& residuals, const MarginalizationProblem& problem) {
  std::unordered_map<const double*, int> point_index;
  for (size_t i = 0; i < problem.points.size(); ++i) point_index[problem.points[i]] = static_cast<int>(i);
  const std::unordered_set<const double*> dense(problem.dense.begin(), problem.dense.end());
  Selection selection;
  selection.by_point.resize(problem.points.size());
  for (const ResidualBlock& block : residuals) {
    int point = -1;
    bool touches = block.is_prior;
    for (const double* p : block.parameters) {
      const auto it = point_index.find(p);
      if (it != point_index.end()) {
        SEMSLAM_CHECK_MSG(point < 0, "a factor on two marginalized points (not an arrow-shaped system)");
        point = it->second;
        touches = true;
      }
      if (dense.count(p) > 0) touches = true;
    }
    if (!touches) continue;
    if (point >= 0) {
      selection.by_point[point].push_back(&block);
    } else {
      selection.rest.push_back(&block);
    }
  }
  return selection;
}

class SystemBuilder {
 public:
  SystemBuilder(const MarginalizationProblem& problem, const Layout& layout)
      : problem_(problem), layout_(layout), H_(Eigen::MatrixXd::Zero(layout.size, layout.size)),
        g_(Eigen::VectorXd::Zero(layout.size)), touched_(problem.kept.size(), 0) {}

  // Accumulates the factors of one point, then eliminates the point (Schur on its 3x3 block).
  void EliminatePoint(const double* point, const std::vector<const ResidualBlock*>& factors);
  // Accumulates a factor without a marginalized point.
  void Add(const ResidualBlock& block);
  MarginalSystem Finish();

 private:
  int Offset(const double* p) const {
    const auto it = layout_.offset.find(p);
    SEMSLAM_CHECK_MSG(it != layout_.offset.end(), "a marginalized factor touches a block neither kept nor marginalized");
    return it->second;
  }
  void Touch(const double* p) {
    const auto it = layout_.kept_index.find(p);
    if (it != layout_.kept_index.end()) touched_[it->second] = 1;
  }

  const MarginalizationProblem& problem_;
  const Layout& layout_;
  Eigen::MatrixXd H_;
  Eigen::VectorXd g_;
  std::vector<char> touched_;
  Linearized lin_;
};

void SystemBuilder::EliminatePoint(const double* point, const std::vector<const ResidualBlock*>& factors) {
  SEMSLAM_CHECK_EQ(problem_.blocks.at(point).tangent, 3);
  Eigen::Matrix3d Hll = Eigen::Matrix3d::Zero();
  Eigen::Vector3d gl = Eigen::Vector3d::Zero();
  std::map<int, Eigen::Matrix<double, 6, 3>> Hpl;  // pose column offset -> block
  for (const ResidualBlock* block : factors) {
    Evaluate(*block, problem_, &lin_);
    const size_t n = block->parameters.size();
    size_t l = n;
    for (size_t i = 0; i < n; ++i)
      if (block->parameters[i] == point) l = i;
    const Eigen::MatrixXd& Jl = lin_.J[l];
    Hll += lin_.wJ[l].transpose() * Jl;
    gl += lin_.wJ[l].transpose() * lin_.r;
    for (size_t a = 0; a < n; ++a) {
      if (a == l || lin_.J[a].size() == 0) continue;
      const double* pa = block->parameters[a];
      SEMSLAM_CHECK_EQ(problem_.blocks.at(pa).tangent, 6);
      const int oa = Offset(pa);
      for (size_t b = 0; b < n; ++b) {
        if (b == l || lin_.J[b].size() == 0) continue;
        const int ob = Offset(block->parameters[b]);
        H_.block(oa, ob, 6, 6) += lin_.wJ[a].transpose() * lin_.J[b];
      }
      g_.segment(oa, 6) += lin_.wJ[a].transpose() * lin_.r;
      auto [it, inserted] = Hpl.try_emplace(oa);
      if (inserted) it->second.setZero();
      it->second += lin_.wJ[a].transpose() * Jl;
      Touch(pa);
    }
  }
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(Hll);
  if (ldlt.info() != Eigen::Success || !(Hll.determinant() > 1e-12)) return;  // unobservable point: not eliminated
  const Eigen::Matrix3d Hll_inv = Hll.inverse();
  for (const auto& [pa, Ba] : Hpl) {
    g_.segment<6>(pa) -= Ba * Hll_inv * gl;
    for (const auto& [pb, Bb] : Hpl) H_.block<6, 6>(pa, pb) -= Ba * Hll_inv * Bb.transpose();
  }
}

void SystemBuilder::Add(const ResidualBlock& block) {
  Evaluate(block, problem_, &lin_);
  const size_t n = block.parameters.size();
  for (size_t a = 0; a < n; ++a) {
    if (lin_.J[a].size() == 0) continue;
    const double* pa = block.parameters[a];
    const int oa = Offset(pa);
    const int ta = static_cast<int>(lin_.J[a].cols());
    Touch(pa);
    g_.segment(oa, ta) += lin_.wJ[a].transpose() * lin_.r;
    for (size_t b = 0; b < n; ++b) {
      if (lin_.J[b].size() == 0) continue;
      const int ob = Offset(block.parameters[b]);
      H_.block(oa, ob, ta, lin_.J[b].cols()) += lin_.wJ[a].transpose() * lin_.J[b];
    }
  }
}

MarginalSystem SystemBuilder::Finish() {
  MarginalSystem out;
  if (layout_.dense_size > 0) {
    SchurMarginalize(H_, g_, layout_.dense_size, &out.H, &out.g);
  } else {
    out.H = H_;
    out.g = g_;
  }
  out.touched = touched_;
  return out;
}

}  // namespace

MarginalSystem MarginalizeSystem(const std::vector<ResidualBlock>& residuals, const MarginalizationProblem& problem) {
  const Layout layout = MakeLayout(problem);
  const Selection selection = SelectResiduals(residuals, problem);
  SystemBuilder builder(problem, layout);
  for (size_t i = 0; i < problem.points.size(); ++i) builder.EliminatePoint(problem.points[i], selection.by_point[i]);
  for (const ResidualBlock* block : selection.rest) builder.Add(*block);
  return builder.Finish();
}

MarginalPrior Marginalize(const std::vector<ResidualBlock>& residuals, const MarginalizationProblem& problem) {
  const MarginalSystem system = MarginalizeSystem(residuals, problem);
  // Offsets of the kept blocks in the reduced system, and of the touched ones in the prior.
  std::vector<int> offset, size;
  MarginalPrior prior;
  int at = 0, m = 0;
  for (size_t i = 0; i < problem.kept.size(); ++i) {
    const int t = problem.blocks.at(problem.kept[i]).tangent;
    if (system.touched[i]) {
      prior.blocks.push_back(problem.kept[i]);
      offset.push_back(at);
      size.push_back(t);
      m += t;
    }
    at += t;
  }
  if (prior.blocks.empty()) return prior;
  Eigen::MatrixXd Hk(m, m);
  Eigen::VectorXd gk(m);
  for (size_t a = 0, ra = 0; a < offset.size(); ra += size[a], ++a) {
    gk.segment(ra, size[a]) = system.g.segment(offset[a], size[a]);
    for (size_t b = 0, rb = 0; b < offset.size(); rb += size[b], ++b)
      Hk.block(ra, rb, size[a], size[b]) = system.H.block(offset[a], offset[b], size[a], size[b]);
  }
  PriorFromHessian(Hk, gk, &prior.J, &prior.r0);
  return prior;
}

}  // namespace semslam::vio::internal
