// A stack as Python holds it: its definition, and one workspace that callers take turns in.
//
// Included by the solvers' bindings only: it releases the GIL while a caller waits for its turn.
#pragma once

#include <mutex>
#include <optional>

#include "../core/bind.hpp"
#include "runs.hpp"

namespace redik {

class SharedStack {
  public:
    explicit SharedStack(std::shared_ptr<const Definition> definition)
        : definition_(std::move(definition)), workspace_(definition_) {}
    const std::shared_ptr<const Definition>& definition() const { return definition_; }

    StepResult step(const Vector& q, const std::optional<Vector>& previous, const std::optional<Vector>& feedforward) {
        const Index nq = definition_->robot->nq(), nv = definition_->robot->nv();
        require(q.size() == nq, "q must be (nq,)");
        require(!previous || previous->size() == nv, "previous must be (nv,)");
        require(!feedforward || feedforward->size() == definition_->resolution.rows(), "feedforward must be (L,)");
        const Vector rest = previous ? *previous : Vector::Zero(nv);
        nb::gil_scoped_release release;
        std::lock_guard<std::mutex> turn(mutex_);
        return workspace_.step(q, rest, feedforward ? &*feedforward : nullptr);
    }

    Outcome run(const Vector& q0, const RunSettings& settings) {
        require(q0.size() == definition_->robot->nq(), "q0 must be (nq,)");
        nb::gil_scoped_release release;
        std::lock_guard<std::mutex> turn(mutex_);
        return redik::run(workspace_, q0, settings);
    }

    Vector integrate(const Vector& q, const Vector& dq) {
        require(q.size() == definition_->robot->nq() && dq.size() == definition_->robot->nv(), "q (nq,), dq (nv,)");
        nb::gil_scoped_release release;
        std::lock_guard<std::mutex> turn(mutex_);
        return workspace_.integrate(q, dq);
    }

    void check_start(const Vector& q) {
        require(q.size() == definition_->robot->nq(), "q must be (nq,)");
        nb::gil_scoped_release release;
        std::lock_guard<std::mutex> turn(mutex_);
        workspace_.check_start(q);
    }

  private:
    std::shared_ptr<const Definition> definition_;
    Workspace workspace_;
    std::mutex mutex_;
};

}  // namespace redik
