#include "runs.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace redik {

namespace {

// A line search's corrector stops below this share of tol, or when the residual no longer halves.
constexpr double PRECISION = 1e-4;

double lower_cost(const StepResult& reply) { return reply.resolved.costs.size() > 1 ? reply.resolved.costs[1] : 0.0; }

Outcome fixed(Workspace& workspace, const Vector& q0, const RunSettings& settings) {
    Outcome out;
    Vector q = q0;
    Vector previous = Vector::Zero(workspace.definition().robot->nv());
    while (true) {
        const StepResult& reply = workspace.step(q, previous);
        if (settings.record) out.history.add(q, reply);
        const double primary = reply.resolved.residual_norms[0];
        out.converged = primary <= settings.tol && reply.resolved.step_norm <= settings.tol;
        if (out.converged || out.iterations == settings.max_iter) {
            out.q = q;
            out.evaluations = out.iterations + 1;
            out.primary = primary;
            out.cost = lower_cost(reply);
            return out;
        }
        previous = reply.resolved.increments.row(0).transpose();
        q = workspace.integrate(q, previous);
        ++out.iterations;
    }
}

// The adaptive damping of a line search: lambda = mu |J_S|_F, mu in {0} u [MU_MIN, MU_MAX], relative to the
// secondary's own scale so that the rule does not depend on the task's units.
constexpr double MU_MIN = 1e-3, MU_MAX = 1e3, MU_FALL = 0.25, MU_RISE = 4.0, MU_RESCUE = 16.0;

class Search {
  public:
    Search(Workspace& workspace, const RunSettings& settings)
        : w_(workspace), s_(settings), zero_(Vector::Zero(workspace.definition().robot->nv())) {
        const Definition& d = w_.definition();
        first_ = d.resolution.dims[0];
        rows_ = d.resolution.dims[1];
        weights_ = d.resolution.weights.segment(first_, rows_);
        damping_ = d.resolution.damping;
    }

    Outcome operator()(const Vector& q0) {
        Vector q = corrected(q0, std::max(s_.max_iter, s_.search.corrector_iter));
        w_.prepare(q, zero_);
        const StepResult* reply = &resolved(0.0);
        Index iterations = 0;
        double accepted = 1.0, mu = 0.0;
        while (true) {
            if (s_.record) out_.history.add(q, *reply);
            const double primary = reply->resolved.residual_norms[0], cost = reply->resolved.costs[1];
            const Vector weighted = weights_.cwiseProduct(reply->residuals.segment(first_, rows_));
            const Matrix jacobian = reply->jacobians.middleRows(first_, rows_);
            const double gradient = (jacobian.transpose() * weighted).norm();
            const bool converged =
                primary <= s_.tol && reply->resolved.stationarity[1] <= s_.search.stationarity * gradient;
            if (converged || iterations == s_.max_iter) return finish(q, converged, iterations, primary, cost);
            const Vector dq_primary = reply->resolved.increments.row(1).transpose();
            const Vector lower = reply->resolved.increments.row(0).transpose() - dq_primary;
            const double slope = weighted.dot(jacobian * lower);
            if (!(slope < 0.0)) return finish(q, false, iterations, primary, cost);
            // Undamped, each search starts from twice the last accepted alpha (at most 1): where the cost is
            // strongly curved, the full step would be halved down to it again at every iteration. Adapting,
            // it starts from 1, since whether the full step holds is what moves the damping.
            double alpha = s_.search.adapt ? 1.0 : std::min(1.0, accepted / s_.search.shrink);
            Vector trial;
            bool found = false;
            while (alpha >= s_.search.min_step) {
                trial = corrected(w_.integrate(q, dq_primary + alpha * lower), s_.search.corrector_iter);
                const StepResult& values = w_.prepare(trial, zero_);
                ++evaluations_;
                if (holds(values, primary, cost + s_.search.armijo * alpha * slope)) {
                    found = true;
                    break;
                }
                alpha *= s_.search.shrink;
            }
            if (!found) {
                // Stalled: a damped direction may still descend, until the damping leaves no step.
                if (!s_.search.adapt || mu >= MU_MAX) return finish(q, false, iterations, primary, cost);
                mu = std::min(MU_MAX, std::max(MU_MIN, mu * MU_RESCUE));
                w_.prepare(q, zero_);
                ++evaluations_;
                reply = &resolved(mu);
                continue;
            }
            if (s_.search.adapt) mu = alpha == 1.0 ? (mu * MU_FALL < MU_MIN ? 0.0 : mu * MU_FALL)
                                                   : std::min(MU_MAX, std::max(MU_MIN, mu * MU_RISE));
            reply = &resolved(mu);
            q = std::move(trial);
            accepted = alpha;
            ++iterations;
        }
    }

  private:
    // Whether a prepared trial keeps the primary (no worse, or within tol) and lowers the cost to `bound`.
    bool holds(const StepResult& values, double primary, double bound) const {
        const auto r = values.residuals.head(first_);
        const auto s = values.residuals.segment(first_, rows_);
        return r.norm() <= std::max(s_.tol, primary) && 0.5 * s.dot(weights_.cwiseProduct(s)) <= bound;
    }

    // The step at the prepared configuration, damped by mu |J_S|_F (never below the stack's damping).
    const StepResult& resolved(double mu) {
        const StepResult& prepared = w_.last();
        const double lambda = mu * prepared.jacobians.middleRows(first_, rows_).norm();
        return w_.resolve_prepared(nullptr, std::max(damping_, lambda));
    }

    // Gauss-Newton steps of the primary alone, to the precision the arithmetic allows: a corrector that
    // stopped at tol would leave the cost uncertain by |grad c| tol, more than Armijo asks near a minimum.
    Vector corrected(Vector q, Index budget) {
        double last = std::numeric_limits<double>::infinity();
        for (Index k = 0; k < budget; ++k) {
            const StepResult& reply = w_.correct(q);
            ++evaluations_;
            const double residual = reply.resolved.residual_norms[0];
            if (residual <= PRECISION * s_.tol || (residual <= s_.tol && residual > 0.5 * last)) break;
            last = residual;
            q = w_.integrate(q, reply.resolved.increments.row(0).transpose());
        }
        return q;
    }

    Outcome finish(const Vector& q, bool converged, Index iterations, double primary, double cost) {
        out_.q = q;
        out_.converged = converged;
        out_.iterations = iterations;
        out_.evaluations = evaluations_ + 1;  // the first step's
        out_.primary = primary;
        out_.cost = cost;
        return std::move(out_);
    }

    Workspace& w_;
    const RunSettings& s_;
    const Vector zero_;
    Index first_ = 0, rows_ = 0;
    Vector weights_;
    double damping_ = 0.0;
    Index evaluations_ = 0;
    Outcome out_;
};

}  // namespace

void History::add(const Vector& at, const StepResult& reply) {
    const Resolved& r = reply.resolved;
    const Index lower = r.costs.size() - 1;
    q.push_back(at);
    primary.push_back(r.residual_norms[0]);
    step.push_back(r.step_norm);
    costs.push_back(r.costs.tail(lower));
    stationarity.push_back(r.stationarity.tail(lower));
}

Outcome run(Workspace& workspace, const Vector& q0, const RunSettings& settings) {
    if (settings.line_search && workspace.definition().tasks.size() > 1) return Search(workspace, settings)(q0);
    return fixed(workspace, q0, settings);
}

}  // namespace redik
