// One kinematics pass: forward kinematics, frame placements and Jacobians, and the kinematic Hessian.
#include <pinocchio/algorithm/frames.hpp>
#include <pinocchio/algorithm/jacobian.hpp>
#include <pinocchio/algorithm/kinematics-derivatives.hpp>
#include <pinocchio/algorithm/kinematics.hpp>

#include <atomic>

#include "pinocchio.hpp"

namespace redik {

namespace {
std::atomic<std::uint64_t> stamps{0};
}  // namespace

Kinematics::Kinematics(std::shared_ptr<const Robot> robot)
    : robot_(std::move(robot)), data_(std::make_unique<Data>(robot_->model().m)), q_(robot_->neutral()) {
    compute(q_);
}

Kinematics::~Kinematics() = default;

void Kinematics::compute(const ConstVectorRef& q) {
    q_ = q;
    pinocchio::computeJointJacobians(robot_->model().m, data_->data, q_);
    data_->hessians = data_->gravity = data_->gravity_jacobian = data_->com = data_->mass = false;
    used_ = 0;
    stamp_ = ++stamps;
}

Kinematics::FrameEntry& Kinematics::entry(Index frame) {
    for (Index k = 0; k < used_; ++k)
        if (frames_[static_cast<size_t>(k)].frame == frame) return frames_[static_cast<size_t>(k)];
    if (used_ == static_cast<Index>(frames_.size())) frames_.emplace_back();
    FrameEntry& e = frames_[static_cast<size_t>(used_++)];
    e.frame = frame;
    e.placed = e.world = e.local = e.derived = false;
    return e;
}

const Placement& Kinematics::placement(Index frame) {
    FrameEntry& e = entry(frame);
    if (!e.placed) {
        e.placement = placement_of(pinocchio::updateFramePlacement(robot_->model().m, data_->data, frame));
        e.placed = true;
    }
    return e.placement;
}

Placement Kinematics::joint_placement(Index joint) const {
    return placement_of(data_->data.oMi[static_cast<size_t>(joint)]);
}

const Matrix6x& Kinematics::jacobian(Index frame, Reference reference) {
    FrameEntry& e = entry(frame);
    const bool world = reference == Reference::WORLD_ALIGNED;
    Matrix6x& out = world ? e.jacobian_world : e.jacobian_local;
    bool& done = world ? e.world : e.local;
    if (!done) {
        out.setZero(6, robot_->nv());
        pinocchio::getFrameJacobian(robot_->model().m, data_->data, frame,
                                    world ? pinocchio::LOCAL_WORLD_ALIGNED : pinocchio::LOCAL, out);
        done = true;
    }
    return out;
}

const Matrix6x& Kinematics::joint_jacobians() const { return data_->data.J; }

const Matrix& Kinematics::jacobian_derivative(Index frame) {
    FrameEntry& e = entry(frame);
    if (!e.derived) {
        const pinocchio::Model& model = robot_->model().m;
        const Index nv = robot_->nv();
        if (!data_->hessians) {
            pinocchio::computeJointKinematicHessians(model, data_->data);
            data_->hessians = true;
        }
        data_->hessian.resize(6, nv, nv);
        data_->hessian.setZero();
        pinocchio::getFrameKinematicHessian(model, data_->data, frame, pinocchio::LOCAL_WORLD_ALIGNED,
                                            data_->hessian);
        // The tensor is column-major (6, nv, nv): entry (a, i, k) = dJ[a, i]/dq_k at a + 6 i + 6 nv k.
        e.derivative = Eigen::Map<const Matrix>(data_->hessian.data(), 6, nv * nv);
        e.derived = true;
    }
    return e.derivative;
}

}  // namespace redik
