#include "joints.hpp"

#include <Eigen/SVD>

namespace redik {

PostureTask::PostureTask(std::shared_ptr<const Robot> robot, Vector reference, std::string name)
    : Task(robot, robot->nv(), std::move(name)) {
    set_reference(reference);
}

void PostureTask::set_reference(const ConstVectorRef& reference) {
    require(reference.size() == robot().nq() && reference.allFinite(), name() + ": q_ref must be finite, (nq,)");
    reference_ = reference;
}

void PostureTask::write(Kinematics& kinematics, VectorRef residual, MatrixRef jacobian) const {
    robot().difference(reference_, kinematics.q(), residual);
    robot().difference_jacobian(reference_, kinematics.q(), jacobian);
}

JointCentringTask::JointCentringTask(std::shared_ptr<const Robot> robot, std::vector<Index> coordinates,
                                     std::vector<Index> tangent, Vector middle, Vector inverse_range, std::string name)
    : Task(std::move(robot), static_cast<Index>(coordinates.size()), std::move(name)),
      coordinates_(std::move(coordinates)),
      tangent_(std::move(tangent)),
      middle_(std::move(middle)),
      inverse_range_(std::move(inverse_range)) {
    require(tangent_.size() == coordinates_.size() && middle_.size() == dim() && inverse_range_.size() == dim(),
            "coordinates, tangent, middle and inverse_range must have one entry per joint");
}

void JointCentringTask::write(Kinematics& kinematics, VectorRef residual, MatrixRef jacobian) const {
    jacobian.setZero();
    for (Index row = 0; row < dim(); ++row) {
        residual[row] = (kinematics.q()[coordinates_[static_cast<size_t>(row)]] - middle_[row]) * inverse_range_[row];
        jacobian(row, tangent_[static_cast<size_t>(row)]) = inverse_range_[row];
    }
}

ManipulabilityTask::ManipulabilityTask(std::shared_ptr<const Robot> robot, Index frame, Index first, Index count,
                                       std::string name)
    : Task(std::move(robot), 1, std::move(name)), frame_(frame), first_(first), count_(count) {}

double ManipulabilityTask::manipulability(Kinematics& kinematics) const {
    const Matrix rows = kinematics.jacobian(frame_).middleRows(first_, count_);
    return Eigen::JacobiSVD<Matrix>(rows).singularValues().prod();
}

void ManipulabilityTask::write(Kinematics& kinematics, VectorRef residual, MatrixRef jacobian) const {
    const Index nv = robot().nv();
    const Matrix rows = kinematics.jacobian(frame_).middleRows(first_, count_);
    const Eigen::JacobiSVD<Matrix> svd(rows, Eigen::ComputeThinU | Eigen::ComputeThinV);
    const Vector& values = svd.singularValues();
    // C = U diag(prod_{j != i} sigma_j) V^T = w (J^+)^T, finite where J loses rank; products without division.
    const Index count = values.size();
    Vector others = Vector::Ones(count);
    double before = 1.0;
    for (Index i = 0; i < count; ++i) {
        others[i] = before;
        before *= values[i];
    }
    double after = 1.0;
    for (Index i = count - 1; i >= 0; --i) {
        others[i] *= after;
        after *= values[i];
    }
    const Matrix cofactor = svd.matrixU() * others.asDiagonal() * svd.matrixV().transpose();
    const Matrix& derivative = kinematics.jacobian_derivative(frame_);
    const double denominator = values.prod() + EPSILON;
    residual[0] = 1.0 / denominator;
    for (Index k = 0; k < nv; ++k) {
        const double gradient = derivative.block(first_, k * nv, count_, nv).cwiseProduct(cofactor).sum();
        jacobian(0, k) = -gradient / (denominator * denominator);
    }
}

}  // namespace redik
