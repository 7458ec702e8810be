#include "stack.hpp"

#include <cmath>
#include <limits>

#include "../core/format.hpp"

namespace redik {

namespace {

const char* method_name(int method) { return method == BEST ? "best" : method == GRADIENT ? "gradient" : "priority"; }

}  // namespace

void Definition::check() const {
    resolution.check();
    require(!tasks.empty() && static_cast<Index>(tasks.size()) == resolution.levels(), "one task per level");
    for (size_t k = 0; k < tasks.size(); ++k) {
        require(tasks[k] != nullptr && &tasks[k]->robot() == robot.get(), "every task belongs to the stack's robot");
        require(tasks[k]->dim() == resolution.dims[k], "each level has the rows of its task");
    }
    require(weighting != Weighting::MATRIX || (matrix.rows() == robot->nv() && matrix.cols() == robot->nv()),
            "the weighting matrix must be (nv, nv)");
    for (const LimitPtr& limit : limits) require(limit != nullptr, "limits must not be None");
}

bool Definition::compiled() const {
    for (const TaskPtr& task : tasks)
        if (!task->compiled()) return false;
    for (const LimitPtr& limit : limits)
        if (!limit->compiled()) return false;
    return true;
}

std::shared_ptr<Definition> Definition::with_primary(TaskPtr primary) const {
    auto out = std::make_shared<Definition>(*this);
    out->tasks[0] = std::move(primary);
    out->check();
    return out;
}

Workspace::Workspace(std::shared_ptr<const Definition> definition) : kinematics_(definition->robot) {
    use(std::move(definition));
}

void Workspace::use(std::shared_ptr<const Definition> definition) {
    require(definition->robot == kinematics_.shared_robot(), "a workspace steps stacks of one robot");
    definition_ = std::move(definition);
    resolution_ = definition_->resolution;
    corrector_ = resolution_;
    corrector_.dims.resize(1);
    corrector_.weights = resolution_.weights.head(resolution_.dims[0]);
    corrector_.gains = Vector::Ones(1);
    states_.clear();
    for (const LimitPtr& limit : definition_->limits) states_.push_back(limit->state());
}

void Workspace::evaluate(const Vector& q, Index levels) {
    const Definition& d = *definition_;
    kinematics_.compute(q);
    Index rows = 0;
    for (Index level = 0; level < levels; ++level) rows += d.tasks[static_cast<size_t>(level)]->dim();
    result_.jacobians.resize(rows, d.robot->nv());
    result_.residuals.resize(rows);
    Index start = 0;
    for (Index level = 0; level < levels; ++level) {
        const Task& task = *d.tasks[static_cast<size_t>(level)];
        task.write(kinematics_, result_.residuals.segment(start, task.dim()),
                   result_.jacobians.middleRows(start, task.dim()));
        start += task.dim();
    }
}

void Workspace::not_finite(const Vector& q) const {
    const Resolved& r = result_.resolved;
    if (r.bad_row >= 0) {
        Index start = 0;
        for (size_t level = 0; level < definition_->tasks.size(); ++level) {
            const Task& task = *definition_->tasks[level];
            if (r.bad_row < start + task.dim())
                throw NumericalError("level " + std::to_string(level) + " (" + task.name() +
                                     ") gave a residual or Jacobian holding NaN or inf (its row " +
                                     std::to_string(r.bad_row - start) + ") at q=" + format_vector(q) +
                                     "; nothing was resolved");
            start += task.dim();
        }
        throw NumericalError("the feed-forward term holds NaN or inf (its row " + std::to_string(r.bad_row) +
                             ") at q=" + format_vector(q) + "; nothing was resolved");
    }
    throw NumericalError(std::string("the '") + method_name(resolution_.method) + "' step is not finite at q=" +
                         format_vector(q) +
                         ": the weighting is not positive definite there, or the task values are too large to resolve");
}

const StepResult& Workspace::step(const Vector& q, const Vector& previous, const Vector* feedforward) {
    prepare_with(q, previous, resolution_);
    return resolve_with(feedforward, resolution_);
}

const StepResult& Workspace::correct(const Vector& q) {
    prepare_with(q, Vector::Zero(definition_->robot->nv()), corrector_);
    return resolve_with(nullptr, corrector_);
}

const StepResult& Workspace::values(const Vector& q) {
    evaluate(q, resolution_.levels());
    prepared_ = nullptr;
    return result_;
}

const StepResult& Workspace::prepare(const Vector& q, const Vector& previous) {
    prepare_with(q, previous, resolution_);
    return result_;
}

const StepResult& Workspace::resolve_prepared(const Vector* feedforward, double damping) {
    require(prepared_ != nullptr, "resolve_prepared() follows prepare()");
    const double stack_damping = prepared_->damping;
    prepared_->damping = damping;
    try {
        resolve_with(feedforward, *prepared_);
    } catch (...) {
        prepared_->damping = stack_damping;
        throw;
    }
    prepared_->damping = stack_damping;
    return result_;
}

void Workspace::prepare_with(const Vector& q, const Vector& previous, Resolution& resolution) {
    const Definition& d = *definition_;
    const Index nv = d.robot->nv();
    q_ = q;
    evaluate(q, resolution.levels());
    if (d.weighting == Weighting::INERTIA) resolution.weighting = kinematics_.mass_matrix();
    if (d.weighting == Weighting::MATRIX) resolution.weighting = d.matrix;
    report_.relaxed.clear();
    rows_.clear(nv);
    if (!d.limits.empty()) {
        box_.lower.setConstant(nv, -std::numeric_limits<double>::infinity());
        box_.upper.setConstant(nv, std::numeric_limits<double>::infinity());
        for (const LimitPtr& limit : d.limits) limit->bound(kinematics_, previous, box_, report_);
        for (size_t k = 0; k < d.limits.size(); ++k) d.limits[k]->rows(kinematics_, rows_, states_[k].get());
    }
    prepared_ = &resolution;
}

const StepResult& Workspace::resolve_with(const Vector* feedforward, Resolution& resolution) {
    result_.resolved = resolve(resolution, result_.jacobians, result_.residuals,
                               definition_->limits.empty() ? nullptr : &box_,
                               rows_.rows.count() > 0 ? &rows_.rows : nullptr, feedforward);
    return guarded();
}

const StepResult& Workspace::trial(double damping) {
    require(prepared_ != nullptr, "trial() follows prepare()");
    const Resolution& resolution = *prepared_;
    if (resolution.levels() != 1 || definition_->limits.empty() || rows_.rows.count() > 0 || resolution.weighted() ||
        !(damping > 0.0))
        return resolve_prepared(nullptr, damping);
    const Index nv = definition_->robot->nv();
    if (!damped_) damped_ = std::make_unique<DampedStep>(nv);
    trial_step_.resize(nv);
    Resolved& resolved = result_.resolved;
    resolved.bad_row = first_non_finite_row(result_.jacobians, result_.residuals);
    if (resolved.bad_row >= 0) not_finite(q_);
    (*damped_)(result_.jacobians, resolution.gains[0] * result_.residuals, damping, box_, trial_step_);
    resolved.increments.resize(2, nv);
    resolved.increments.row(0) = trial_step_.transpose();
    resolved.increments.row(1) = trial_step_.transpose();
    resolved.step_norm = trial_step_.allFinite() ? trial_step_.norm() : std::numeric_limits<double>::quiet_NaN();
    resolved.active.resize(0);
    resolved.conflict = false;
    resolved.row_scale = 1.0;
    resolved.box_kept = true;
    return guarded();
}

const StepResult& Workspace::guarded() {
    const Definition& d = *definition_;
    const bool limited = !d.limits.empty();
    const Vector& q = q_;
    Resolved& resolved = result_.resolved;
    if (!std::isfinite(resolved.step_norm)) not_finite(q);
    result_.active.clear();
    for (Index row = 0; row < resolved.active.size(); ++row)
        if (resolved.active[row]) result_.active.push_back(rows_.names[static_cast<size_t>(row)]);
    result_.relaxed = report_.relaxed;
    result_.scale = resolved.row_scale;
    if (resolved.conflict && !resolved.box_kept)
        result_.relaxed.push_back("the box of the step: shortened towards no motion so that the collision rows hold");
    // The guards: each may shorten the resolved step, every level alike.
    double admitted = 1.0;
    if (limited) {
        direction_ = resolved.increments.row(0).transpose();
        // Two pointers of capture, which std::function holds without allocating.
        const Landing landing = [this, &admitted](double fraction) -> const Vector& {
            landing_ = integrate(q_, (admitted * fraction) * direction_);
            return landing_;
        };
        for (size_t k = 0; k < d.limits.size(); ++k)
            admitted *= d.limits[k]->admit(kinematics_, admitted * direction_, landing, states_[k].get());
    }
    if (admitted < 1.0) {
        resolved.increments *= admitted;
        resolved.step_norm *= admitted;
        result_.scale *= admitted;
    }
    return result_;
}

Vector Workspace::integrate(const Vector& q, const Vector& dq) {
    Vector out(q.size());
    integrate(q, dq, out);
    return out;
}

void Workspace::integrate(const Vector& q, const Vector& dq, Vector& out) {
    out.resize(q.size());
    definition_->robot->integrate(q, dq, out);
    for (const LimitPtr& limit : definition_->limits) limit->project(q, out);
}

void Workspace::check_start(const Vector& q) {
    kinematics_.compute(q);
    for (size_t k = 0; k < definition_->limits.size(); ++k)
        definition_->limits[k]->check_start(kinematics_, states_[k].get());
}

}  // namespace redik

namespace redik {

bool Workspace::clear(const Vector& q) {
    kinematics_.compute(q);
    for (size_t k = 0; k < definition_->limits.size(); ++k)
        if (!definition_->limits[k]->clear(kinematics_, states_[k].get())) return false;
    return true;
}

}  // namespace redik
