// A user's Limit subclass written in Python, called back from the compiled loop, its answers checked.
//
// The documented home is redik/limits/base.py.
#pragma once

#include <memory>

#include "limit.hpp"

namespace redik {

class PythonLimit final : public Limit {
  public:
    struct Callbacks;
    PythonLimit(std::shared_ptr<const Robot> robot, std::string name, std::shared_ptr<Callbacks> callbacks);
    ~PythonLimit() override;
    void bound(Kinematics& kinematics, const Vector& previous, Box& box, Report& report) const override;
    void rows(Kinematics& kinematics, RowsBuilder& rows, LimitState* state) const override;
    double admit(Kinematics& kinematics, const Vector& dq, const Landing& landing, LimitState* state) const override;
    void project(const Vector& from, VectorRef q) const override;
    bool compiled() const override { return false; }

  private:
    std::shared_ptr<const Robot> robot_;
    std::shared_ptr<Callbacks> callbacks_;
};

}  // namespace redik
