#include "task.hpp"

namespace redik {

Vector Task::rate(Kinematics&, const ConstVectorRef&) const {
    throw InvalidInput(name_ + " has no target that a trajectory can move");
}

void Task::follow(const Sample&) { throw InvalidInput(name_ + " has no target that a trajectory can move"); }

}  // namespace redik
