#include "point.hpp"

namespace redik {

PointTask::PointTask(std::shared_ptr<const Robot> robot, Index frame, std::vector<Index> axes, Vector target,
                     std::string name)
    : Task(std::move(robot), static_cast<Index>(axes.size()), std::move(name)), frame_(frame), axes_(std::move(axes)) {
    for (const Index axis : axes_) require(0 <= axis && axis < 3, "axes are 0 (x), 1 (y) and 2 (z)");
    set_target(target);
}

void PointTask::set_target(const ConstVectorRef& target) {
    require(target.size() == dim() && target.allFinite(), this->name() + ": the target must be finite, of size dim");
    target_ = target;
}

void PointTask::write(Kinematics& kinematics, VectorRef residual, MatrixRef jacobian) const {
    const bool com = frame_ < 0;
    const Vector3 point = com ? kinematics.com() : kinematics.placement(frame_).translation;
    for (Index row = 0; row < dim(); ++row) {
        const Index axis = axes_[static_cast<size_t>(row)];
        residual[row] = point[axis] - target_[row];
        if (com)
            jacobian.row(row) = kinematics.com_jacobian().row(axis);
        else
            jacobian.row(row) = kinematics.jacobian(frame_).row(axis);
    }
}

Vector PointTask::rate(Kinematics&, const ConstVectorRef& velocity) const {
    require(velocity.size() == dim(), name() + ": the target's velocity must be (dim,)");
    return -velocity;
}

void PointTask::follow(const Sample& sample) {
    require(!sample.placed, name() + " follows points, not placements");
    set_target(sample.point);
}

}  // namespace redik
