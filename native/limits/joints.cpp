#include "joints.hpp"

#include <cmath>

namespace redik {

PositionLimit::PositionLimit(std::shared_ptr<const Robot> robot) : Limit("position limits"), robot_(std::move(robot)) {}

void PositionLimit::bound(Kinematics& kinematics, const Vector& previous, Box& box, Report& report) const {
    const Robot& robot = *robot_;
    const Vector& q = kinematics.q();
    for (Index v = 0; v < robot.nv(); ++v) {
        const Index i = robot.limit_index()[v];
        if (i < 0) continue;
        double low = robot.lower()[i] - q[i], high = robot.upper()[i] - q[i];
        if (low > 0.0 || high < 0.0) {
            // Outside its range (a start there): it may stay or move back, at the other limits' pace.
            report.relaxed.push_back("position limit of " + robot.joint_name(robot.tangent_joint(v)));
            low = std::min(low, 0.0);
            high = std::max(high, 0.0);
        }
        if (!narrow(box, v, low, high))
            report.relaxed.push_back("position limit of " + robot.joint_name(robot.tangent_joint(v)));
    }
    (void)previous;
}

void PositionLimit::project(const Vector& from, VectorRef q) const {
    const Robot& robot = *robot_;
    for (Index i = 0; i < q.size(); ++i) {
        const double lower = std::min(robot.lower()[i], from[i]), upper = std::max(robot.upper()[i], from[i]);
        q[i] = std::min(std::max(q[i], lower), upper);
    }
}

VelocityLimit::VelocityLimit(std::shared_ptr<const Robot> robot, double dt, Vector velocity, Vector acceleration)
    : Limit("velocity limits"),
      robot_(std::move(robot)),
      dt_(dt),
      velocity_(std::move(velocity)),
      acceleration_(std::move(acceleration)) {
    require(std::isfinite(dt_) && dt_ > 0.0, "dt must be a finite duration > 0");
    require(velocity_.size() == robot_->nv() && (velocity_.array() > 0.0).all(), "velocity must be (nv,), > 0");
    require(acceleration_.size() == 0 || (acceleration_.size() == robot_->nv() && (acceleration_.array() > 0.0).all()),
            "acceleration must be (nv,), > 0, or none");
}

void VelocityLimit::bound(Kinematics&, const Vector& previous, Box& box, Report& report) const {
    const Robot& robot = *robot_;
    for (Index v = 0; v < robot.nv(); ++v) {
        const double step = velocity_[v] * dt_;
        if (!narrow(box, v, -step, step))
            report.relaxed.push_back("velocity limit of " + robot.joint_name(robot.tangent_joint(v)));
        if (acceleration_.size() == 0) continue;
        const double change = acceleration_[v] * dt_ * dt_;
        if (!narrow(box, v, previous[v] - change, previous[v] + change))
            report.relaxed.push_back("acceleration limit of " + robot.joint_name(robot.tangent_joint(v)));
    }
}

}  // namespace redik
