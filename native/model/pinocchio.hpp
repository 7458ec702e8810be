// Pinocchio's model and data as the model room keeps them: private to model/*.cpp.
//
// Only robot.cpp, kinematics.cpp and dynamics.cpp include this, each instantiating a few of
// Pinocchio's algorithms, so that the slowest part of the build runs on several cores.
#pragma once

#include <pinocchio/multibody.hpp>

#include "kinematics.hpp"
#include "robot.hpp"

namespace redik {

struct Robot::Model {
    pinocchio::Model m;
};

struct Kinematics::Data {
    explicit Data(const pinocchio::Model& model) : data(model) {}
    pinocchio::Data data;
    std::unique_ptr<pinocchio::Data> dynamics;  // gravity, inertia, centre of mass: never data's Jacobians
    bool hessians = false, gravity = false, gravity_jacobian = false, com = false, mass = false;
    Vector gravity_value;
    Matrix gravity_derivative, mass_matrix;
    Vector3 com_value;
    Matrix3x com_jacobian;
    pinocchio::Data::Tensor3x hessian;

    pinocchio::Data& dynamic(const pinocchio::Model& model) {
        if (!dynamics) dynamics = std::make_unique<pinocchio::Data>(model);
        return *dynamics;
    }
};

inline Placement placement_of(const pinocchio::SE3& m) { return {m.rotation(), m.translation()}; }

}  // namespace redik
