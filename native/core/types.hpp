// The vocabulary of every room: Eigen's dense types, and the errors that cross into Python.
//
// Matrices are Eigen's column-major MatrixXd; arrays from NumPy are copied into them at the
// bindings, and tasks write their rows into blocks of the stacked Jacobian.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <stdexcept>
#include <string>

namespace redik {

using Index = Eigen::Index;
using Vector = Eigen::VectorXd;
using Matrix = Eigen::MatrixXd;
using Vector3 = Eigen::Vector3d;
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix3 = Eigen::Matrix3d;
using Matrix4 = Eigen::Matrix4d;
using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Matrix6x = Eigen::Matrix<double, 6, Eigen::Dynamic>;
using Matrix3x = Eigen::Matrix<double, 3, Eigen::Dynamic>;
// Writable views: a task's rows of a stacked Jacobian are a block of it.
using VectorRef = Eigen::Ref<Vector>;
using MatrixRef = Eigen::Ref<Matrix>;
using ConstVectorRef = Eigen::Ref<const Vector>;
using ConstMatrixRef = Eigen::Ref<const Matrix>;

// A rigid placement: rotation R and translation p, x_world = R x_local + p.
struct Placement {
    Matrix3 rotation = Matrix3::Identity();
    Vector3 translation = Vector3::Zero();

    Placement operator*(const Placement& other) const {
        return {rotation * other.rotation, rotation * other.translation + translation};
    }
    Placement inverse() const { return {rotation.transpose(), -(rotation.transpose() * translation)}; }
    Vector3 act(const Vector3& point) const { return rotation * point + translation; }
    Matrix4 homogeneous() const {
        Matrix4 out = Matrix4::Identity();
        out.topLeftCorner<3, 3>() = rotation;
        out.topRightCorner<3, 1>() = translation;
        return out;
    }
};

// A target at one time, what a trajectory gives and a task follows: a point (d) or a placement, and its
// velocity ((d), or (dp/dt, w) (6) for a placement).
struct Sample {
    bool placed = false;
    Vector point;
    Placement placement;
    Vector velocity;
};

// Errors of redik's own: the bindings raise them as redik.errors.InvalidInput and NumericalError.
struct InvalidInput : std::invalid_argument {
    using std::invalid_argument::invalid_argument;
};
struct NumericalError : std::runtime_error {
    using std::runtime_error::runtime_error;
};

inline void require(bool condition, const std::string& message) {
    if (!condition) throw InvalidInput(message);
}

inline bool all_finite(const Eigen::Ref<const Matrix>& m) { return m.allFinite(); }

}  // namespace redik
