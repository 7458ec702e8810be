#include "joints.hpp"

#include <cmath>

namespace redik {

PositionLimit::PositionLimit(std::shared_ptr<const Robot> robot, bool wrap)
    : Limit("position limits"), robot_(std::move(robot)), wrap_(wrap) {}

void wrap(VectorRef q, const Robot& robot) {
    const double turn = 2.0 * M_PI;
    for (Index i = 0; i < q.size(); ++i) {
        const double lower = robot.lower()[i], upper = robot.upper()[i];
        if (robot.periodic()[i]) {
            if (q[i] > upper)
                q[i] -= turn * std::ceil((q[i] - upper) / turn);
            else if (q[i] < lower)
                q[i] += turn * std::ceil((lower - q[i]) / turn);
        }
        q[i] = std::min(std::max(q[i], lower), upper);
    }
}

void PositionLimit::bound(Kinematics& kinematics, const Vector& previous, Box& box, Report& report) const {
    const Robot& robot = *robot_;
    const Vector& q = kinematics.q();
    for (Index v = 0; v < robot.nv(); ++v) {
        const Index i = robot.limit_index()[v];
        if (i < 0 || (wrap_ && robot.periodic()[i])) continue;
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
    if (wrap_) {
        wrap(q, robot);
        return;
    }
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
