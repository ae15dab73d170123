// The `se3_chart` parameterization: a camera pose stored as chart coordinates ξ = [ρ; ω]
// (translation first, as the se(3) tangent of docs/design.md) around a fixed anchor pose A = [R_a |
// t_a] and a fixed pivot c (a point of D's output frame):
//
//   D(ξ) = [Exp(ω)·R_a | Exp(ω)·(t_a − c) + c + ρ]                               (chart)
//
// ω turns the camera about the pivot, ρ translates it. D(0) = A, and to first order at ξ = 0 the
// chart is the left update e^ε·A of se3 (10.6) with ε = [δρ + [c]×·δω; δω]: the same tangent as
// (10.18) / (10.20) for c = 0, a fixed linear change of it otherwise. Away from 0, a step δ in ξ
// moves the pose by the left perturbation
//
//   ε_ω = J_l(ω)·δω,   ε_ρ = δρ + [ρ + c]×·J_l(ω)·δω,                          (chart′)
//
// with J_l the SO(3) left Jacobian, exp(ω + δ) ≈ exp(J_l(ω)·δ)·exp(ω) [Sola18, App. B]. The
// chart is regular while |ω| < 2π. The pivot changes the LM path, not the solution: c = 0 turns a
// world-to-camera D about the camera centre (its second-order error grows with the points'
// depth), c = t_a about the world origin (the update of se3_decoupled and of Ceres' angle-axis
// camera, whose error grows with the points' distance from the origin).
//
// Ceres sees the block as Euclidean (no manifold: no ambient Jacobian to multiply by a
// PlusJacobian for every residual), and the trigonometry of Exp(ω) is done once per camera and
// evaluation point by ChartCache, a ceres::EvaluationCallback, instead of once per residual.
#pragma once

#include <ceres/evaluation_callback.h>

#include <vector>

#include "se3ba/core/types.h"

namespace se3ba {

// The fixed part of a camera's chart: the anchor pose A (ξ = 0) and the pivot c. Implicit from a
// pose: pivot 0.
struct ChartAnchor {
  ChartAnchor(const PoseMat& anchor_pose = PoseMat::Identity(),
              const Vec3& anchor_pivot = Vec3::Zero())
      : pose(anchor_pose), pivot(anchor_pivot) {}
  PoseMat pose;
  Vec3 pivot;
};

// One camera's pose at chart coordinates xi, with what the cost needs for its Jacobian.
struct ChartPoint {
  Vec6 xi = Vec6::Zero();  // the coordinates this was computed at
  Mat3 R = Mat3::Identity();
  Vec3 t = Vec3::Zero();
  Mat3 J_l = Mat3::Identity();         // SO(3) left Jacobian J_l(ω)
  Vec3 rho_plus_pivot = Vec3::Zero();  // ρ + c: what Exp(ω) turns about (the cost's Jacobian)

  // True if this was computed at exactly these coordinates (equal values; on every residual's
  // hot path, so inline).
  bool at(const double* chart_coordinates) const {
    bool same = true;
    for (int k = 0; k < 6; ++k) same &= xi[k] == chart_coordinates[k];
    return same;
  }
};

// (chart): D(ξ) around `anchor`, and J_l(ω).
ChartPoint chart_point(const ChartAnchor& anchor, const double* xi);

// D(ξ) = [Exp(ω)·R_a | Exp(ω)·(t_a − c) + c + ρ] as a 3×4 matrix.
PoseMat chart_to_pose(const ChartAnchor& anchor, const Vec6& xi);

// ξ with chart_to_pose(anchor, ξ) = D: ω = Log(R·R_aᵀ), ρ = t − c − Exp(ω)·(t_a − c) (|ω| ≤ π).
Vec6 pose_to_chart(const ChartAnchor& anchor, const PoseMat& D);

// The anchors of a problem's cameras and their ChartPoints at the current evaluation point.
// PrepareForEvaluation reads every camera's ξ from `blocks` (camera i at blocks + i·stride, the
// user's parameter storage, which Ceres updates before calling it) and recomputes its ChartPoint.
// A cost holds a pointer to its camera's ChartPoint and falls back to computing it when the point
// is stale (ChartPoint::at), so it is correct when evaluated without this callback too.
class ChartCache final : public ceres::EvaluationCallback {
 public:
  ChartCache(std::vector<ChartAnchor> anchors, const double* blocks, int stride);

  void PrepareForEvaluation(bool evaluate_jacobians, bool new_evaluation_point) override;

  int num_cameras() const { return static_cast<int>(anchors_.size()); }
  const ChartAnchor& anchor(int camera) const { return anchors_[camera]; }
  const ChartPoint& point(int camera) const { return points_[camera]; }
  // Every camera's ξ, as PrepareForEvaluation reads it.
  const double* chart_coordinates(int camera) const { return blocks_ + camera * stride_; }

 private:
  std::vector<ChartAnchor> anchors_;
  std::vector<ChartPoint> points_;  // never resized after construction: costs point into it
  const double* blocks_;
  int stride_;
};

}  // namespace se3ba
