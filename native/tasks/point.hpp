// Points of the world along chosen axes: a frame's origin, the centre of mass.
//
// The documented homes are redik/tasks/position.py and redik/tasks/com.py.
#pragma once

#include <vector>

#include "task.hpp"

namespace redik {

// r(q) = p(q)[axes] - target, for the point p of a frame's origin (frame >= 0) or the centre of mass (-1).
class PointTask final : public Task {
  public:
    PointTask(std::shared_ptr<const Robot> robot, Index frame, std::vector<Index> axes, Vector target,
              std::string name);
    void write(Kinematics& kinematics, VectorRef residual, MatrixRef jacobian) const override;
    // -velocity: r = p - target falls as the target moves.
    Vector rate(Kinematics& kinematics, const ConstVectorRef& velocity) const override;
    void follow(const Sample& sample) override;
    std::shared_ptr<Task> clone() const override { return std::make_shared<PointTask>(*this); }

    const Vector& target() const { return target_; }
    void set_target(const ConstVectorRef& target);

  private:
    Index frame_;
    std::vector<Index> axes_;
    Vector target_;
};

}  // namespace redik
