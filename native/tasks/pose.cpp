#include "pose.hpp"

#include <Eigen/Geometry>

#include "../model/lie.hpp"

namespace redik {

PoseTask::PoseTask(std::shared_ptr<const Robot> robot, Index frame_b, Index frame_a, const Placement& target,
                   std::string name)
    : Task(std::move(robot), 6, std::move(name)), frame_b_(frame_b), frame_a_(frame_a) {
    set_target(target);
}

void PoseTask::set_target(const Placement& target) {
    require(target.rotation.allFinite() && target.translation.allFinite(), name() + ": the target must be finite");
    target_ = target;
    target_inverse_ = target.inverse();
}

Placement PoseTask::placement(Kinematics& kinematics) const {
    const Placement& b = kinematics.placement(frame_b_);
    return frame_a_ < 0 ? b : kinematics.placement(frame_a_).inverse() * b;
}

void PoseTask::write(Kinematics& kinematics, VectorRef residual, MatrixRef jacobian) const {
    if (frame_a_ < 0) {
        pose_error(target_inverse_, kinematics.placement(frame_b_), kinematics.jacobian(frame_b_), residual, jacobian);
        return;
    }
    // X = M_a^{-1} M_b moves with v_b - (v_a + w_a x (p_b - p_a)), seen in frame a's axes.
    const Placement a = kinematics.placement(frame_a_);
    const Vector3 offset = kinematics.placement(frame_b_).translation - a.translation;
    const Matrix6x& jacobian_a = kinematics.jacobian(frame_a_);
    Matrix6x relative = kinematics.jacobian(frame_b_) - jacobian_a;
    for (Index column = 0; column < relative.cols(); ++column)
        relative.col(column).head<3>() += offset.cross(jacobian_a.col(column).tail<3>());
    const Matrix3 rt = a.rotation.transpose();
    relative.topRows<3>() = rt * relative.topRows<3>();
    relative.bottomRows<3>() = rt * relative.bottomRows<3>();
    pose_error(target_inverse_, placement(kinematics), relative, residual, jacobian);
}

Vector PoseTask::rate(Kinematics& kinematics, const ConstVectorRef& velocity) const {
    require(velocity.size() == 6, name() + ": the target's velocity must be (dp/dt, w), (6,)");
    return pose_residual_rate(target_inverse_, placement(kinematics), velocity);
}

void PoseTask::follow(const Sample& sample) {
    require(sample.placed, name() + " follows placements, not points");
    set_target(sample.placement);
}

ContactTask::ContactTask(std::shared_ptr<const Robot> robot, std::vector<PoseTask> poses, std::string name)
    : Task(std::move(robot), 6 * static_cast<Index>(poses.size()), std::move(name)), poses_(std::move(poses)) {}

void ContactTask::write(Kinematics& kinematics, VectorRef residual, MatrixRef jacobian) const {
    for (size_t k = 0; k < poses_.size(); ++k) {
        const Index start = 6 * static_cast<Index>(k);
        poses_[k].write(kinematics, residual.segment(start, 6), jacobian.middleRows(start, 6));
    }
}

}  // namespace redik
