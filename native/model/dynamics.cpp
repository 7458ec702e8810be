// What the dynamics give the tasks: gravity and its derivative, the centre of mass, the inertia.
#include <pinocchio/algorithm/center-of-mass.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/algorithm/rnea.hpp>

#include "pinocchio.hpp"

namespace redik {

const Vector& Kinematics::gravity() {
    if (!data_->gravity) {
        const pinocchio::Model& model = robot_->model().m;
        data_->gravity_value = pinocchio::computeGeneralizedGravity(model, data_->dynamic(model), q_);
        data_->gravity = true;
    }
    return data_->gravity_value;
}

const Matrix& Kinematics::gravity_jacobian() {
    if (!data_->gravity_jacobian) {
        const pinocchio::Model& model = robot_->model().m;
        data_->gravity_derivative.setZero(robot_->nv(), robot_->nv());
        pinocchio::computeGeneralizedGravityDerivatives(model, data_->dynamic(model), q_,
                                                        data_->gravity_derivative);
        data_->gravity_jacobian = true;
    }
    return data_->gravity_derivative;
}

const Vector3& Kinematics::com() {
    com_jacobian();
    return data_->com_value;
}

const Matrix3x& Kinematics::com_jacobian() {
    if (!data_->com) {
        const pinocchio::Model& model = robot_->model().m;
        pinocchio::Data& dynamics = data_->dynamic(model);
        data_->com_jacobian = pinocchio::jacobianCenterOfMass(model, dynamics, q_, false);
        data_->com_value = dynamics.com[0];
        data_->com = true;
    }
    return data_->com_jacobian;
}

const Matrix& Kinematics::mass_matrix() {
    if (!data_->mass) {
        const pinocchio::Model& model = robot_->model().m;
        pinocchio::Data& dynamics = data_->dynamic(model);
        pinocchio::crba(model, dynamics, q_);
        data_->mass_matrix = dynamics.M;
        data_->mass_matrix.triangularView<Eigen::StrictlyLower>() = data_->mass_matrix.transpose();
        data_->mass = true;
    }
    return data_->mass_matrix;
}

}  // namespace redik
