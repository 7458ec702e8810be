// Box limits on the joints: positions, velocities, accelerations.
//
// The documented homes are redik/limits/position.py and redik/limits/velocity.py.
#pragma once

#include "limit.hpp"

namespace redik {

// robot.lower <= q (+) dq <= robot.upper, for the bounded coordinates (robot.limit_index).
class PositionLimit final : public Limit {
  public:
    // With `wrap`, the revolute joints whose range spans a full turn are not bounded but brought back into
    // their range by whole turns, which moves no frame (the reach phase of IK).
    PositionLimit(std::shared_ptr<const Robot> robot, bool wrap);
    // lower - q <= dq <= upper - q; a joint outside its range may stay or move back, not further out.
    void bound(Kinematics& kinematics, const Vector& previous, Box& box, Report& report) const override;
    // Clip into the limits, widened to where a joint outside them started; wrap the full-turn joints.
    void project(const Vector& from, VectorRef q) const override;

  private:
    std::shared_ptr<const Robot> robot_;
    bool wrap_;
};

// Bring q within [lower, upper] in place: by whole turns where periodic, else by clipping.
void wrap(VectorRef q, const Robot& robot);

// |dq| <= v dt, and |dq - previous| <= a dt^2 with accelerations.
class VelocityLimit final : public Limit {
  public:
    VelocityLimit(std::shared_ptr<const Robot> robot, double dt, Vector velocity, Vector acceleration);
    void bound(Kinematics& kinematics, const Vector& previous, Box& box, Report& report) const override;
    double dt() const { return dt_; }
    const Vector& velocity() const { return velocity_; }
    const Vector& acceleration() const { return acceleration_; }

  private:
    std::shared_ptr<const Robot> robot_;
    double dt_;
    Vector velocity_, acceleration_;  // acceleration empty: none
};

}  // namespace redik
