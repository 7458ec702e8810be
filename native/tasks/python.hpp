// A user's Task subclass written in Python, called back from the compiled loop: the documented slower path.
//
// The documented home is redik/tasks/base.py. Each call takes the GIL, hands Python the loop's own
// Kinematics (no second pass) and two NumPy buffers, and copies them back; stacks holding one run on
// one thread.
#pragma once

#include <memory>

#include "task.hpp"

namespace redik {

class PythonTask final : public Task {
  public:
    // The Python Task (owner) and a bridge whose write(owner, kinematics, residual, jacobian) fills the
    // buffers and rate(owner, kinematics, velocity) returns dr/dt.
    struct Callbacks;
    PythonTask(std::shared_ptr<const Robot> robot, Index dim, std::string name, std::shared_ptr<Callbacks> callbacks);
    ~PythonTask() override;
    void write(Kinematics& kinematics, VectorRef residual, MatrixRef jacobian) const override;
    Vector rate(Kinematics& kinematics, const ConstVectorRef& velocity) const override;
    bool compiled() const override { return false; }
    std::shared_ptr<Task> clone() const override { return std::make_shared<PythonTask>(*this); }

  private:
    std::shared_ptr<Callbacks> callbacks_;
};

}  // namespace redik
