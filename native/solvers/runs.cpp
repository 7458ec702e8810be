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

class Search {
  public:
    Search(Workspace& workspace, const RunSettings& settings) : w_(workspace), s_(settings) {}

    Outcome operator()(const Vector& q0) {
        const Definition& d = w_.definition();
        const Index first = d.resolution.dims[0], rows = d.resolution.dims[1];
        const Vector weights = d.resolution.weights.segment(first, rows);
        Vector q = corrected(q0, std::max(s_.max_iter, s_.search.corrector_iter));
        const StepResult* reply = &w_.step(q, Vector::Zero(d.robot->nv()));
        ++evaluations_;
        Index iterations = 0;
        double accepted = 1.0;
        while (true) {
            if (s_.record) out_.history.add(q, *reply);
            const double primary = reply->resolved.residual_norms[0], cost = reply->resolved.costs[1];
            const Vector weighted = weights.cwiseProduct(reply->residuals.segment(first, rows));
            const Matrix jacobian = reply->jacobians.middleRows(first, rows);
            const double gradient = (jacobian.transpose() * weighted).norm();
            const bool converged =
                primary <= s_.tol && reply->resolved.stationarity[1] <= s_.search.stationarity * gradient;
            if (converged || iterations == s_.max_iter) return finish(q, converged, iterations, primary, cost);
            const Vector dq_primary = reply->resolved.increments.row(1).transpose();
            const Vector lower = reply->resolved.increments.row(0).transpose() - dq_primary;
            const double slope = weighted.dot(jacobian * lower);
            if (!(slope < 0.0)) return finish(q, false, iterations, primary, cost);
            // Each search starts from twice the last accepted alpha (at most 1): where the cost is strongly
            // curved, the full step would be halved down to it again at every iteration.
            double alpha = std::min(1.0, accepted / s_.search.shrink);
            Vector trial;
            while (true) {
                trial = corrected(w_.integrate(q, dq_primary + alpha * lower), s_.search.corrector_iter);
                reply = &w_.step(trial, Vector::Zero(d.robot->nv()));
                ++evaluations_;
                if (reply->resolved.residual_norms[0] <= std::max(s_.tol, primary) &&
                    reply->resolved.costs[1] <= cost + s_.search.armijo * alpha * slope)
                    break;
                alpha *= s_.search.shrink;
                if (alpha < s_.search.min_step) return finish(q, false, iterations, primary, cost);
            }
            q = std::move(trial);
            accepted = alpha;
            ++iterations;
        }
    }

  private:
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
        out_.evaluations = evaluations_;
        out_.primary = primary;
        out_.cost = cost;
        return std::move(out_);
    }

    Workspace& w_;
    const RunSettings& s_;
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
