#include "reach.hpp"

#include <cmath>
#include <limits>

#include "../limits/joints.hpp"
#include "../model/lie.hpp"

namespace redik {

namespace {

// Levenberg-Marquardt: damping^2 = lambda E; lambda adapts to the trial outcomes.
constexpr double LAMBDA_START = 1e-2;
constexpr double LAMBDA_DOWN = 2.0;
constexpr double LAMBDA_UP = 8.0;
constexpr double LAMBDA_MIN = 1e-12;
// Stuck: E has not fallen below STALL_RATIO times its value STALL_WINDOW trials ago, or NEAR_WINDOW trials ago
// once E < NEAR_ENERGY (|r| below 1.4 cm or 0.8 degrees), where the iteration can crawl towards a target that
// needs a singular configuration, at the edge of the workspace.
constexpr Index STALL_WINDOW = 5;
constexpr Index NEAR_WINDOW = 10;
constexpr double NEAR_ENERGY = 1e-4;
constexpr double STALL_RATIO = 0.5;
// Random draws allowed to find one restart configuration that keeps every limit.
constexpr Index RESTART_DRAWS = 100;
// The secondary walk: trust radius on max |dq_i|, the corrector's budget, the costs' relative change at rest.
constexpr double RADIUS_START = 0.25;
constexpr double RADIUS_MAX = 1.0;
constexpr Index CORRECTOR_ITER = 10;
constexpr double COST_RTOL = 1e-10;

double energy_of(const Vector& residual) { return 0.5 * residual.squaredNorm(); }

// Whether the new lower-level costs are lexicographically lower: the first that changes falls.
bool lower_costs(const Vector& candidate, const Vector& reference) {
    for (Index k = 0; k < candidate.size(); ++k) {
        const double margin = 1e-12 * std::max(1.0, std::fabs(reference[k]));
        if (candidate[k] < reference[k] - margin) return true;
        if (candidate[k] > reference[k] + margin) return false;
    }
    return false;
}

}  // namespace

std::uint64_t Random::next() {
    std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

double Random::uniform(double low, double high) {
    return low + (high - low) * (static_cast<double>(next() >> 11) * 0x1.0p-53);
}

Vector random_configuration(const Robot& robot, Random& random) {
    Vector tangent(robot.nv()), q(robot.nq());
    for (Index v = 0; v < robot.nv(); ++v) tangent[v] = random.uniform(-M_PI, M_PI);
    robot.integrate(robot.neutral(), tangent, q);
    for (Index i = 0; i < robot.nq(); ++i)
        if (std::isfinite(robot.lower()[i]) && std::isfinite(robot.upper()[i]))
            q[i] = random.uniform(robot.lower()[i], robot.upper()[i]);
    return q;
}

Reach::Reach(std::shared_ptr<const Definition> primary, double tol) : definition_(std::move(primary)), tol_(tol) {
    require(definition_->tasks.size() == 1, "the reach phase resolves the primary alone");
    require(definition_->tasks[0]->dim() == 3 || definition_->tasks[0]->dim() == 6, "a point or a pose");
    require(tol_ > 0.0, "tol must be > 0");
}

bool Reach::within(const Vector& residual) const {
    const double tol2 = tol_ * tol_;
    return residual.head<3>().squaredNorm() <= tol2 && (residual.size() == 3 || residual.tail<3>().squaredNorm() <= tol2);
}

Attempt Reach::descend(Workspaces& workspaces, Vector q, Index max_iter, Iterates* record) const {
    Workspace* current = &workspaces.first;
    Workspace* trial = &workspaces.second;
    const Index nv = definition_->robot->nv();
    const Vector rest = Vector::Zero(nv);
    double energy = energy_of(current->prepare(q, rest).residuals);
    if (record) {
        record->q.push_back(q);
        record->norms.push_back(std::sqrt(2.0 * energy));
    }
    bool converged = within(current->last().residuals);
    double scale = LAMBDA_START;
    std::vector<double> energies{energy};
    energies.reserve(static_cast<size_t>(std::min<Index>(max_iter, 1024)) + 1);  // max_iter may be any count
    Vector increment(nv), candidate(q.size());
    Index steps = 0;
    while (!converged && steps < max_iter) {
        increment = current->trial(std::sqrt(scale * energy)).resolved.increments.row(0).transpose();
        current->integrate(q, increment, candidate);
        const double trial_energy = energy_of(trial->prepare(candidate, rest).residuals);
        ++steps;
        if (trial_energy < energy) {
            std::swap(current, trial);
            q.swap(candidate);
            energy = trial_energy;
            converged = within(current->last().residuals);
            if (record) {
                record->q.push_back(q);
                record->norms.push_back(std::sqrt(2.0 * energy));
            }
            scale = std::max(scale / LAMBDA_DOWN, LAMBDA_MIN);
        } else {
            scale *= LAMBDA_UP;
        }
        energies.push_back(energy);
        const Index count = static_cast<Index>(energies.size());
        const Index window = energy < NEAR_ENERGY ? NEAR_WINDOW : STALL_WINDOW;
        if (count > window && energy > STALL_RATIO * energies[static_cast<size_t>(count - 1 - window)]) break;
    }
    return {std::move(q), current->last().residuals, energy, steps, converged};
}

Vector Reach::random_configuration(Random& random) const { return redik::random_configuration(*definition_->robot, random); }

Solved Reach::solve(Workspaces& workspaces, Vector start, Index max_iter, Index restarts, std::uint64_t seed,
                    bool keep_iterates) const {
    wrap(start, *definition_->robot);
    Random random(seed);
    Solved best;
    for (Index attempt = 0;; ++attempt) {
        Vector from;
        if (attempt == 0) {
            from = std::move(start);
            workspaces.first.check_start(from);
        } else {
            bool found = false;
            for (Index draw = 0; draw < RESTART_DRAWS && !found; ++draw) {
                from = random_configuration(random);
                found = workspaces.first.clear(from);
            }
            if (!found) {
                best.restarts = attempt - 1;
                break;
            }
        }
        Iterates iterates;
        Attempt outcome = descend(workspaces, std::move(from), max_iter, keep_iterates ? &iterates : nullptr);
        best.iterations += outcome.steps;
        if (attempt == 0 || outcome.converged || outcome.energy < best.attempt.energy) {
            best.attempt = std::move(outcome);
            best.iterates = std::move(iterates);
        }
        if (best.attempt.converged || attempt == restarts) {
            best.restarts = attempt;
            break;
        }
    }
    std::tie(best.position_error, best.rotation_error) = errors(best.attempt.residual);
    return best;
}

std::pair<double, double> Reach::errors(Workspace& workspace, const Vector& q) const {
    return errors(workspace.values(q).residuals);
}

std::pair<double, double> Reach::errors(const Vector& residual) {
    if (residual.size() == 3) return {residual.norm(), 0.0};
    // The pose residual log6(T^-1 M) = (v, w): |w| is the rotation angle; the offset is V(w) v, recovered from
    // the placement of the error.
    const Placement error = exp6(residual);
    return {error.translation.norm(), residual.tail<3>().norm()};
}

Walk Reach::serve(Workspaces& workspaces, Workspace& walk, Vector q, Index max_iter) const {
    Walk out;
    const Index nv = definition_->robot->nv();
    const Vector rest = Vector::Zero(nv);
    const StepResult* reply = &walk.step(q, rest);
    Vector direction = reply->resolved.increments.row(0).transpose();
    const Index lower = reply->resolved.costs.size() - 1;
    Vector costs = reply->resolved.costs.tail(lower);
    double radius = RADIUS_START;
    for (Index k = 0; k < max_iter; ++k) {
        const double largest = direction.cwiseAbs().maxCoeff();
        if (largest <= tol_ || radius <= tol_) {
            out.converged = true;
            break;
        }
        Vector candidate = walk.integrate(q, std::min(1.0, radius / largest) * direction);
        wrap(candidate, *definition_->robot);
        if (!workspaces.first.clear(candidate)) {
            ++out.steps;
            radius /= 4.0;
            continue;
        }
        const Attempt corrected = descend(workspaces, candidate, CORRECTOR_ITER, nullptr);
        out.steps += 1 + corrected.steps;
        if (corrected.converged) {
            reply = &walk.step(corrected.q, rest);
            const Vector new_costs = reply->resolved.costs.tail(lower);
            if (lower_costs(new_costs, costs)) {
                const bool settled = ((new_costs - costs).cwiseAbs().array() <= COST_RTOL * costs.cwiseAbs().array()).all();
                q = corrected.q;
                direction = reply->resolved.increments.row(0).transpose();
                costs = new_costs;
                out.q_rows.push_back(q);
                out.norm_rows.push_back(reply->resolved.residual_norms[0]);
                out.cost_rows.push_back(costs);
                if (settled) {
                    out.converged = true;
                    break;
                }
                radius = std::min(2.0 * radius, RADIUS_MAX);
                continue;
            }
        }
        radius /= 4.0;
    }
    out.q = q;
    return out;
}

}  // namespace redik
