// A robot as the compiled rooms see it: Pinocchio's model, handed over from Python.
//
// The documented home is redik/model/robot.py. The model crosses the line as the text of
// pinocchio.Model.saveToString() and is rebuilt here by Pinocchio's own loadFromString, in
// Pinocchio's templates instantiated in this library; the Python side checks that the two
// place every frame alike. Only model/pinocchio.cpp sees Pinocchio's headers.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "../core/types.hpp"

namespace redik {

class Robot {
  public:
    // The model of pinocchio.Model.saveToString(); every limit and index below is derived from it.
    explicit Robot(const std::string& serialized);
    ~Robot();
    Robot(const Robot&) = delete;
    Robot& operator=(const Robot&) = delete;

    Index nq() const { return nq_; }
    Index nv() const { return nv_; }
    Index njoints() const;
    Index nframes() const;
    // The joint that moves a frame, and the tangent coordinates (idx_v, nv) of a joint.
    Index frame_joint(Index frame) const;
    Index joint_velocity_index(Index joint) const;
    Index joint_velocity_count(Index joint) const;
    Index joint_parent(Index joint) const;
    // Which tangent coordinates move each joint's body (njoints, nv); row 0, the world, moves with none.
    const Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>& supports() const { return supports_; }
    // The placement of a joint in its parent's frame, and the total mass.
    Placement joint_placement_in_parent(Index joint) const;
    double mass() const;
    std::string joint_kind(Index joint) const;
    std::string joint_name(Index joint) const;
    // The joint whose motion each tangent coordinate is, for reports (its name: joint_name).
    Index tangent_joint(Index v) const { return tangent_joint_[v]; }

    // Position limits (nq), +-inf where unbounded; for each tangent coordinate the q coordinate whose
    // limits bound it, or -1; which coordinates are revolute joints spanning a full turn.
    const Vector& lower() const { return lower_; }
    const Vector& upper() const { return upper_; }
    const Eigen::Matrix<Index, Eigen::Dynamic, 1>& limit_index() const { return limit_index_; }
    const Eigen::Matrix<bool, Eigen::Dynamic, 1>& periodic() const { return periodic_; }
    // The URDF's joint speeds (nv), +inf where it gives none.
    const Vector& velocity_limit() const { return velocity_limit_; }

    // q (+) dq, q1 (-) q0, and d(q1 (-) q0)/dq1 (nv, nv), on the joints' manifolds.
    void integrate(const ConstVectorRef& q, const ConstVectorRef& dq, VectorRef out) const;
    void difference(const ConstVectorRef& q0, const ConstVectorRef& q1, VectorRef out) const;
    void difference_jacobian(const ConstVectorRef& q0, const ConstVectorRef& q1, MatrixRef out) const;
    Vector neutral() const;
    // Whether the (cos, sin) pairs and quaternions of q have unit norm, to tol.
    bool normalized(const ConstVectorRef& q, double tol) const;

    struct Model;  // pinocchio::Model, complete in model/pinocchio.cpp only
    const Model& model() const { return *model_; }

  private:
    std::unique_ptr<Model> model_;
    Index nq_ = 0, nv_ = 0;
    Vector lower_, upper_, velocity_limit_;
    Eigen::Matrix<Index, Eigen::Dynamic, 1> limit_index_, tangent_joint_;
    Eigen::Matrix<bool, Eigen::Dynamic, 1> periodic_;
    Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic> supports_;
};

}  // namespace redik
