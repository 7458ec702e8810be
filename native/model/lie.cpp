#include "lie.hpp"

#include <pinocchio/spatial.hpp>

namespace redik {

namespace {
pinocchio::SE3 se3(const Placement& p) { return pinocchio::SE3(p.rotation, p.translation); }
}  // namespace

Vector3 log3(const Matrix3& rotation) { return pinocchio::log3(rotation); }

Vector6 log6(const Placement& placement) { return pinocchio::log6(se3(placement)).toVector(); }

Placement exp6(const Vector6& twist) {
    const pinocchio::SE3 m = pinocchio::exp6(pinocchio::Motion(twist));
    return {m.rotation(), m.translation()};
}

void log6_and_jacobian(const Placement& placement, Vector6& log, Matrix6& jacobian) {
    const pinocchio::SE3 m = se3(placement);
    log = pinocchio::log6(m).toVector();
    pinocchio::Jlog6(m, jacobian);
}

bool rigid(const Matrix4& m, Placement& out) {
    if (!m.allFinite()) return false;
    if (m(3, 0) != 0.0 || m(3, 1) != 0.0 || m(3, 2) != 0.0 || m(3, 3) != 1.0) return false;
    const Matrix3 rotation = m.topLeftCorner<3, 3>();
    if ((rotation.transpose() * rotation - Matrix3::Identity()).cwiseAbs().maxCoeff() > 1e-9) return false;
    if (!(rotation.determinant() > 0.0)) return false;
    out = {rotation, m.topRightCorner<3, 1>()};
    return true;
}

Placement rigid_placement(const Matrix4& m, const std::string& name) {
    Placement out;
    require(rigid(m, out), name + " must be a finite rigid transform (4, 4)");
    return out;
}

void pose_error(const Placement& target_inverse, const Placement& placement, const Eigen::Ref<const Matrix6x>& world,
                VectorRef residual, MatrixRef jacobian) {
    Vector6 log;
    Matrix6 jlog;
    log6_and_jacobian(target_inverse * placement, log, jlog);
    residual = log;
    // The local Jacobian is the world-aligned one with both halves turned into the frame's axes: Jlog6 and that
    // turn make one (6, 6) factor.
    const Matrix3 rt = placement.rotation.transpose();
    Matrix6 factor;
    factor.leftCols<3>().noalias() = jlog.leftCols<3>() * rt;
    factor.rightCols<3>().noalias() = jlog.rightCols<3>() * rt;
    for (Index column = 0; column < world.cols(); ++column)
        Eigen::Map<Vector6>(jacobian.col(column).data()).noalias() =
            factor * Eigen::Map<const Vector6>(world.col(column).data());
}

Vector6 pose_residual_rate(const Placement& target_inverse, const Placement& placement, const Vector6& velocity) {
    Matrix6 jlog;
    pinocchio::Jlog6(se3(target_inverse * placement), jlog);
    const Vector3 target_position = -(target_inverse.rotation.transpose() * target_inverse.translation);
    const Matrix3 rt = placement.rotation.transpose();
    const Vector3 angular = velocity.tail<3>();
    Vector6 seen;
    seen.head<3>() = rt * (velocity.head<3>() + angular.cross(placement.translation - target_position));
    seen.tail<3>() = rt * angular;
    return -(jlog * seen);
}

}  // namespace redik
