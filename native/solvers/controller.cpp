#include "controller.hpp"

#include <cmath>

namespace redik {

Controller::Controller(std::shared_ptr<const Definition> definition, double dt, std::vector<Followed> followed)
    : definition_(std::move(definition)), dt_(dt), followed_(std::move(followed)), workspace_(definition_) {
    require(std::isfinite(dt_) && dt_ > 0.0, "dt must be a finite period > 0");
    for (const Followed& f : followed_)
        require(0 <= f.level && f.level < definition_->resolution.levels() && f.trajectory != nullptr,
                "each trajectory follows a level of the stack");
    reset();
}

void Controller::reset() {
    std::lock_guard<std::mutex> turn(mutex_);
    previous_ = Vector::Zero(definition_->robot->nv());
}

const StepResult& Controller::update_locked(const Vector& q, double t) {
    const Definition& d = *definition_;
    samples_.resize(followed_.size());
    for (size_t k = 0; k < followed_.size(); ++k) {
        samples_[k] = followed_[k].trajectory->at(t);
        d.tasks[static_cast<size_t>(followed_[k].level)]->follow(samples_[k]);
    }
    workspace_.prepare(q, previous_);
    feedforward_.setZero(d.resolution.rows());
    for (size_t k = 0; k < followed_.size(); ++k) {
        const Index level = followed_[k].level;
        Index start = 0;
        for (Index above = 0; above < level; ++above) start += d.resolution.dims[static_cast<size_t>(above)];
        const Task& task = *d.tasks[static_cast<size_t>(level)];
        feedforward_.segment(start, task.dim()) = -dt_ * task.rate(workspace_.kinematics(), samples_[k].velocity);
    }
    const StepResult& step = workspace_.resolve_prepared(&feedforward_, d.resolution.damping);
    previous_ = step.resolved.increments.row(0).transpose();
    return step;
}

StepResult Controller::update(const Vector& q, double t) {
    std::lock_guard<std::mutex> turn(mutex_);
    return update_locked(q, t);
}

Tracked Controller::track(const Vector& q0, double start, Index steps) {
    std::lock_guard<std::mutex> turn(mutex_);
    const Index nq = definition_->robot->nq(), nv = definition_->robot->nv(), k = definition_->resolution.levels();
    Tracked out{Matrix(steps + 1, nq), Matrix(steps, nv), Matrix(steps, k), Matrix(steps, k),
                Eigen::Matrix<bool, Eigen::Dynamic, Eigen::Dynamic>(steps, nv)};
    Vector q = q0;
    out.q.row(0) = q.transpose();
    for (Index index = 0; index < steps; ++index) {
        const StepResult& step = update_locked(q, start + dt_ * static_cast<double>(index));
        out.errors.row(index) = step.resolved.residual_norms.transpose();
        out.costs.row(index) = step.resolved.costs.transpose();
        out.saturated.row(index) = step.resolved.saturated.transpose();
        const Vector dq = step.resolved.increments.row(0).transpose();
        out.dq.row(index) = dq.transpose();
        q = workspace_.integrate(q, dq);
        out.q.row(index + 1) = q.transpose();
    }
    return out;
}

}  // namespace redik
