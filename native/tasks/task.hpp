// The task interface: a residual r(q) and its Jacobian, read from one kinematics pass.
//
// The documented home is redik/tasks/base.py. Each built-in task of redik/tasks/ is one class
// here; a user's Task subclass written in Python is called back (tasks/python.hpp).
#pragma once

#include <memory>
#include <string>

#include "../model/kinematics.hpp"

namespace redik {

class Task {
  public:
    Task(std::shared_ptr<const Robot> robot, Index dim, std::string name)
        : robot_(std::move(robot)), dim_(dim), name_(std::move(name)) {}
    virtual ~Task() = default;

    Index dim() const { return dim_; }
    const Robot& robot() const { return *robot_; }
    const std::shared_ptr<const Robot>& shared_robot() const { return robot_; }
    // How errors name the task, e.g. "PoseTask(frame='panda_hand_tcp')".
    const std::string& name() const { return name_; }

    // r(q) into residual (dim) and dr/dq into jacobian (dim, nv), from kinematics already at q.
    virtual void write(Kinematics& kinematics, VectorRef residual, MatrixRef jacobian) const = 0;
    // How fast r changes (dim) when the target moves at `velocity` and q stays: what a tracking law feeds
    // forward. Tasks without a target that a trajectory can move throw InvalidInput.
    virtual Vector rate(Kinematics& kinematics, const ConstVectorRef& velocity) const;
    // Move the target to a trajectory's sample (its velocity is for rate).
    virtual void follow(const Sample& sample);
    // Whether the task may be evaluated on several threads at once, without the GIL.
    virtual bool compiled() const { return true; }
    // A copy with its own target, for a batch of problems that differ only by it.
    virtual std::shared_ptr<Task> clone() const = 0;

  private:
    std::shared_ptr<const Robot> robot_;
    Index dim_;
    std::string name_;
};

using TaskPtr = std::shared_ptr<Task>;

}  // namespace redik
