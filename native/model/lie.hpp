// The SE(3) logarithm and its Jacobian, from Pinocchio, for the pose tasks and the trajectories.
//
// The documented home is redik/model/lie.py. Pinocchio's conventions: log6(M) = (v, w), linear part
// first, with M = exp6(v, w); Jlog6(M) is the derivative of log6(M exp6(d)) at d = 0.
#pragma once

#include "../core/types.hpp"

namespace redik {

Vector3 log3(const Matrix3& rotation);
Vector6 log6(const Placement& placement);
Placement exp6(const Vector6& twist);
// log6(M) and Jlog6(M) at once.
void log6_and_jacobian(const Placement& placement, Vector6& log, Matrix6& jacobian);

// Whether m (4, 4) is a finite rigid transform: rotation with R^T R = I to 1e-9 and det R > 0,
// last row (0, 0, 0, 1). Returns its placement in `out` when it is.
bool rigid(const Matrix4& m, Placement& out);
// m's placement; throws InvalidInput naming `name` unless m is a finite rigid transform.
Placement rigid_placement(const Matrix4& m, const std::string& name);

// The pose error r = log6(T^{-1} M) (6) and its Jacobian Jlog6(T^{-1} M) J_local (6, nv), from the
// world-aligned frame Jacobian; target_inverse is T^{-1}.
void pose_error(const Placement& target_inverse, const Placement& placement, const Eigen::Ref<const Matrix6x>& world,
                VectorRef residual, MatrixRef jacobian);

// How fast log6(T^{-1} M) changes when T moves at velocity (dp_T/dt, w_T) in the axes M and T are in, M still:
// -Jlog6(E) (R_M^T (dp_T/dt + w_T x (p_M - p_T)), R_M^T w_T), E = T^{-1} M.
Vector6 pose_residual_rate(const Placement& target_inverse, const Placement& placement, const Vector6& velocity);

}  // namespace redik
