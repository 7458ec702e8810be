// One kinematics pass at a configuration, shared by every task and limit that reads it.
//
// The documented home is redik/model/kinematics.py. compute(q) runs Pinocchio's forward kinematics
// with the joint Jacobians; everything else (frame placements and Jacobians, the kinematic Hessian,
// gravity and its derivative, the centre of mass, the inertia) is computed on first request and kept
// until the next compute(). A Kinematics is one thread's: it owns its Pinocchio data.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "robot.hpp"

namespace redik {

enum class Reference : int { WORLD_ALIGNED = 0, LOCAL = 1 };

class Kinematics {
  public:
    explicit Kinematics(std::shared_ptr<const Robot> robot);
    ~Kinematics();
    Kinematics(const Kinematics&) = delete;
    Kinematics& operator=(const Kinematics&) = delete;

    // The pass at q (nq): forward kinematics and joint Jacobians; forgets what was computed before.
    void compute(const ConstVectorRef& q);
    const Vector& q() const { return q_; }
    const Robot& robot() const { return *robot_; }
    const std::shared_ptr<const Robot>& shared_robot() const { return robot_; }
    // A number that changes at every compute(), here and in every other Kinematics.
    std::uint64_t stamp() const { return stamp_; }

    // World placement of a frame, and of a joint's body.
    const Placement& placement(Index frame);
    Placement joint_placement(Index joint) const;
    // Frame Jacobian (6, nv), linear rows first: world-aligned (velocity of the frame's origin and
    // angular velocity in world axes) or local (the body twist).
    const Matrix6x& jacobian(Index frame, Reference reference = Reference::WORLD_ALIGNED);
    // Every joint's Jacobian in the world frame, side by side (6, nv): Pinocchio's data.J.
    const Matrix6x& joint_jacobians() const;
    // dJ/dq of the world-aligned frame Jacobian: (6, nv * nv), block k (columns k nv .. (k + 1) nv) is dJ/dq_k.
    const Matrix& jacobian_derivative(Index frame);
    const Vector& gravity();
    const Matrix& gravity_jacobian();
    const Vector3& com();
    const Matrix3x& com_jacobian();
    // The joint-space inertia M(q), symmetric (nv, nv).
    const Matrix& mass_matrix();

  private:
    struct Data;  // pinocchio::Data and the caches, complete in model/pinocchio.cpp only
    struct FrameEntry {
        Index frame;
        bool placed = false, world = false, local = false, derived = false;
        Placement placement;
        Matrix6x jacobian_world, jacobian_local;
        Matrix derivative;
    };
    FrameEntry& entry(Index frame);

    std::shared_ptr<const Robot> robot_;
    std::unique_ptr<Data> data_;
    Vector q_;
    std::uint64_t stamp_ = 0;
    std::vector<FrameEntry> frames_;  // those asked for since compute(), in order of first request
    Index used_ = 0;
};

}  // namespace redik
