// The robot: Pinocchio's model rebuilt from its serialised text, and what is derived from it.
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/serialization.hpp>

#include <cmath>
#include <limits>
#include <set>

#include "pinocchio.hpp"

namespace redik {

namespace {

// Pinocchio stores "no limit" as the largest double; anything this big is unbounded.
constexpr double UNBOUNDED = 1e300;
const double INF = std::numeric_limits<double>::infinity();

// Pinocchio 4.1's serialization leaves a mimic joint's extended sizes unset (they are not archived), and a
// Data of such a model crashes; the joint is rebuilt from what was archived (its joint, scaling, offset and
// indices), as Pinocchio's own constructor would build it.
void repair_mimic_joints(pinocchio::Model& model) {
    for (auto& joint : model.joints) {
        if (joint.shortname() != "JointModelMimic") continue;
        const auto old = boost::get<pinocchio::JointModelMimic>(joint.toVariant());
        pinocchio::JointModelMimic fixed(old.jmodel(), old.scaling(), old.offset());
        fixed.setMimicIndexes(old.jmodel().id(), old.idx_q(), old.idx_v(), old.jmodel().idx_vExtended());
        fixed.setIndexes(old.id(), 0, 0, old.idx_vExtended());
        joint = fixed;
    }
}

bool is_revolute(const std::string& kind) {
    return kind == "JointModelRX" || kind == "JointModelRY" || kind == "JointModelRZ" ||
           kind == "JointModelRevoluteUnaligned";
}

}  // namespace

Robot::Robot(const std::string& serialized) : model_(std::make_unique<Model>()) {
    pinocchio::Model& model = model_->m;
    try {
        model.loadFromString(serialized);
    } catch (const std::exception& error) {
        throw InvalidInput(std::string("Pinocchio cannot read this serialised model: ") + error.what());
    }
    repair_mimic_joints(model);
    nq_ = model.nq;
    nv_ = model.nv;
    lower_ = model.lowerPositionLimit;
    upper_ = model.upperPositionLimit;
    limit_index_ = Eigen::Matrix<Index, Eigen::Dynamic, 1>::Constant(nv_, -1);
    periodic_ = Eigen::Matrix<bool, Eigen::Dynamic, 1>::Constant(nq_, false);
    for (Index j = 1; j < model.njoints; ++j) {
        const auto& joint = model.joints[static_cast<size_t>(j)];
        // (cos, sin) pairs and quaternions: their stored limits bound the representation, not the motion.
        if (joint.nq() != joint.nv()) {
            lower_.segment(joint.idx_q(), joint.nq()).setConstant(-INF);
            upper_.segment(joint.idx_q(), joint.nq()).setConstant(INF);
        }
    }
    for (Index i = 0; i < nq_; ++i) {
        if (lower_[i] <= -UNBOUNDED) lower_[i] = -INF;
        if (upper_[i] >= UNBOUNDED) upper_[i] = INF;
    }
    std::set<Index> directing(model.mimicked_joints.begin(), model.mimicked_joints.end());
    for (Index j = 1; j < model.njoints; ++j) {
        const auto& joint = model.joints[static_cast<size_t>(j)];
        if (joint.nq() == joint.nv()) {
            for (int offset = 0; offset < joint.nv(); ++offset) {
                const Index coordinate = joint.idx_q() + offset;
                if (std::isfinite(lower_[coordinate]) || std::isfinite(upper_[coordinate]))
                    limit_index_[joint.idx_v() + offset] = coordinate;
            }
        }
        // A joint that another mimics is not periodic: the mimic turns by 2 pi times its multiplier.
        if (is_revolute(joint.shortname()) && !directing.count(j))
            periodic_[joint.idx_q()] = upper_[joint.idx_q()] - lower_[joint.idx_q()] >= 2.0 * M_PI;
    }
    tangent_joint_ = Eigen::Matrix<Index, Eigen::Dynamic, 1>::Zero(nv_);
    for (Index j = 1; j < model.njoints; ++j) {
        const auto& joint = model.joints[static_cast<size_t>(j)];
        for (int offset = 0; offset < joint.nv(); ++offset) tangent_joint_[joint.idx_v() + offset] = j;
    }
    velocity_limit_ = model.velocityLimit;
    for (Index v = 0; v < nv_; ++v)
        if (!(velocity_limit_[v] > 0.0) || !std::isfinite(velocity_limit_[v])) velocity_limit_[v] = INF;
    supports_ = Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>::Constant(model.njoints, nv_, false);
    for (Index j = 1; j < model.njoints; ++j) {
        const auto& path = model.supports[static_cast<size_t>(j)];
        for (size_t k = 1; k < path.size(); ++k) {
            const auto& ancestor = model.joints[path[k]];
            for (int offset = 0; offset < ancestor.nv(); ++offset) supports_(j, ancestor.idx_v() + offset) = true;
        }
    }
}

Robot::~Robot() = default;

Index Robot::njoints() const { return model_->m.njoints; }
Index Robot::nframes() const { return model_->m.nframes; }
Index Robot::frame_joint(Index frame) const { return model_->m.frames[static_cast<size_t>(frame)].parentJoint; }
Index Robot::joint_velocity_index(Index joint) const { return model_->m.joints[static_cast<size_t>(joint)].idx_v(); }
Index Robot::joint_velocity_count(Index joint) const { return model_->m.joints[static_cast<size_t>(joint)].nv(); }
Index Robot::joint_parent(Index joint) const { return model_->m.parents[static_cast<size_t>(joint)]; }
Placement Robot::joint_placement_in_parent(Index joint) const {
    return placement_of(model_->m.jointPlacements[static_cast<size_t>(joint)]);
}
std::string Robot::joint_kind(Index joint) const { return model_->m.joints[static_cast<size_t>(joint)].shortname(); }
std::string Robot::joint_name(Index joint) const { return model_->m.names[static_cast<size_t>(joint)]; }

double Robot::mass() const {
    double total = 0.0;
    for (size_t j = 1; j < model_->m.inertias.size(); ++j) total += model_->m.inertias[j].mass();
    return total;
}

void Robot::integrate(const ConstVectorRef& q, const ConstVectorRef& dq, VectorRef out) const {
    pinocchio::integrate(model_->m, q, dq, out);
}

void Robot::difference(const ConstVectorRef& q0, const ConstVectorRef& q1, VectorRef out) const {
    pinocchio::difference(model_->m, q0, q1, out);
}

void Robot::difference_jacobian(const ConstVectorRef& q0, const ConstVectorRef& q1, MatrixRef out) const {
    out.setZero();
    pinocchio::dDifference(model_->m, q0, q1, out, pinocchio::ARG1);
}

Vector Robot::neutral() const { return pinocchio::neutral(model_->m); }

bool Robot::normalized(const ConstVectorRef& q, double tol) const {
    return pinocchio::isNormalized(model_->m, q, tol);
}

}  // namespace redik
