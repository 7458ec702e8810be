#include "dynamics.hpp"

namespace redik {

StaticTorqueTask::StaticTorqueTask(std::shared_ptr<const Robot> robot, Index frame, const Vector6& wrench,
                                   std::string name)
    : Task(robot, robot->nv(), std::move(name)), frame_(frame), wrench_(wrench) {}

void StaticTorqueTask::write(Kinematics& kinematics, VectorRef residual, MatrixRef jacobian) const {
    const Index nv = robot().nv();
    residual.noalias() = kinematics.jacobian(frame_).transpose() * wrench_;
    // Column i + nv k of the derivative is dJ[:, i]/dq_k: w^T of it is ds_i/dq_k.
    const Eigen::RowVectorXd contracted = wrench_.transpose() * kinematics.jacobian_derivative(frame_);
    jacobian = Eigen::Map<const Matrix>(contracted.data(), nv, nv);
}

GravityTorqueTask::GravityTorqueTask(std::shared_ptr<const Robot> robot, std::vector<Index> rows, std::string name)
    : Task(std::move(robot), static_cast<Index>(rows.size()), std::move(name)), rows_(std::move(rows)) {}

void GravityTorqueTask::write(Kinematics& kinematics, VectorRef residual, MatrixRef jacobian) const {
    const Vector& gravity = kinematics.gravity();
    const Matrix& derivative = kinematics.gravity_jacobian();
    for (Index row = 0; row < dim(); ++row) {
        residual[row] = gravity[rows_[static_cast<size_t>(row)]];
        jacobian.row(row) = derivative.row(rows_[static_cast<size_t>(row)]);
    }
}

}  // namespace redik
