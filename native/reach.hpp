// The reach phase of IK: Levenberg-Marquardt on one frame's pose or position, saturated at the joint
// limits, with random restarts. The documented home, with the algorithm, is redik/solvers/reach.py.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <tuple>
#include <utility>
#include <vector>

#include "chain.hpp"
#include "lie.hpp"
#include "limits.hpp"
#include "methods.hpp"

namespace redik {

// Levenberg-Marquardt: damping^2 = lambda E; lambda adapts to the trial outcomes.
constexpr double LAMBDA_START = 1e-2;
constexpr double LAMBDA_DOWN = 2.0;
constexpr double LAMBDA_UP = 8.0;
constexpr double LAMBDA_MIN = 1e-12;
// Stuck: E has not fallen below STALL_RATIO times its value STALL_WINDOW trials ago, or NEAR_WINDOW trials ago
// once E < NEAR_ENERGY (|r| below 1.4 cm or 0.8 degrees), where the iteration can crawl towards a target
// that needs a singular configuration, at the edge of the workspace.
constexpr Index STALL_WINDOW = 5;
constexpr Index NEAR_WINDOW = 10;
constexpr double NEAR_ENERGY = 1e-4;
constexpr double STALL_RATIO = 0.5;

// Random draws allowed to find one restart configuration that the clearance accepts.
constexpr Index RESTART_DRAWS = 100;

// What keeps the iterates clear of obstacles when the IK has collision limits (redik.solvers.ik._Clearance).
class Clearance {
  public:
    virtual ~Clearance() = default;
    // An attempt starts at q: the floors of its pairs are taken there.
    virtual void begin(const double* q) = 0;
    // Whether an accepted trial at q keeps every pair at its floor (the floors then move to q).
    virtual bool keeps(const double* q) = 0;
    // Whether q keeps every pair at the margin, so that a restart may start there.
    virtual bool clear(const double* q) = 0;
};

// SplitMix64 (Steele, Lea and Flood, OOPSLA 2014): the restarts' configurations from one 64-bit seed,
// the same on every platform.
class Random {
  public:
    explicit Random(std::uint64_t seed) : state_(seed) {}
    std::uint64_t next() {
        std::uint64_t z = (state_ += 0x9e3779b97f4a7c15ULL);
        z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
        z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
        return z ^ (z >> 31);
    }
    // Uniform in [low, high), from the top 53 bits.
    double uniform(double low, double high) {
        return low + (high - low) * (static_cast<double>(next() >> 11) * 0x1.0p-53);
    }

  private:
    std::uint64_t state_;
};

// The target of the frame: a pose, given by its inverse T^{-1} (4, 4) row-major, or a point (3,).
struct Target {
    const double* values;
    bool pose;
    Index dim() const { return pose ? 6 : 3; }
};

// The residual r (dim,) and its Jacobian (dim, nv) at one configuration.
struct Evaluation {
    Vector residual;
    Matrix jacobian;
    Evaluation(Index dim, Index nv) : residual(static_cast<size_t>(dim)), jacobian(dim, nv) {}
};

// The accepted iterates of one attempt: configurations (rows of nq) and residual norms.
struct Iterates {
    Vector q;
    Vector norms;
    void add(const Vector& at, double norm) {
        q.insert(q.end(), at.begin(), at.end());
        norms.push_back(norm);
    }
};

struct Attempt {
    Vector q;
    double energy = 0.0;
    Index steps = 0;
    bool converged = false;
};

struct Solved {
    Attempt attempt;   // the converged attempt, or the one with the lowest E
    Iterates iterates; // its accepted iterates (when asked for)
    Index iterations = 0;
    Index restarts = 0;
    double position_error = 0.0;  // m
    double rotation_error = 0.0;  // rad, 0 for a point
};

class Reach {
  public:
    // lower, upper, periodic: (nq,); index: (nv,), the q coordinate that bounds each step, -1 where unbounded
    // or periodic (those are wrapped instead).
    Reach(std::shared_ptr<FrameKinematics> kinematics, Vector lower, Vector upper, std::vector<Index> index,
          std::vector<std::uint8_t> periodic, double tol)
        : kinematics_(std::move(kinematics)),
          lower_(std::move(lower)),
          upper_(std::move(upper)),
          index_(std::move(index)),
          periodic_(std::move(periodic)),
          tol2_(tol * tol) {}

    FrameKinematics& kinematics() const { return *kinematics_; }

    // One attempt from q (within the limits): until converged, stuck, or max_iter trial steps.
    // With a clearance, a trial that lowers E but takes a pair below its floor is rejected all the same.
    Attempt descend(Vector q, const Target& target, Index max_iter, Iterates* record,
                    Clearance* clearance = nullptr) const {
        const Index nq = kinematics_->nq, nv = kinematics_->nv, dim = target.dim();
        Evaluation current(dim, nv), trial(dim, nv);
        Scratch scratch(nv);
        evaluate(q.data(), target, current, scratch);
        double energy = 0.5 * squared(current.residual.data(), dim);
        if (record) record->add(q, std::sqrt(2.0 * energy));
        bool converged = within(current.residual);
        if (clearance) clearance->begin(q.data());
        double scale = LAMBDA_START;
        std::vector<double> energies{energy};
        Index steps = 0;
        Vector step_lower(static_cast<size_t>(nv)), step_upper(static_cast<size_t>(nv)), dq(static_cast<size_t>(nv));
        Vector candidate(static_cast<size_t>(nq));
        DampedStep step(nv);
        while (!converged && steps < max_iter) {
            for (Index v = 0; v < nv; ++v) {
                step_lower[v] = -std::numeric_limits<double>::infinity();
                step_upper[v] = std::numeric_limits<double>::infinity();
            }
            tangent_bounds(in(q), in(lower_), in(upper_), {index_.data(), nv, 1}, out(step_lower), out(step_upper));
            step(current.jacobian.data.data(), dim, current.residual.data(), std::sqrt(scale * energy),
                 step_lower.data(), step_upper.data(), dq.data());
            kinematics_->integrate(q.data(), dq.data(), candidate.data());
            wrap(out(candidate), in(lower_), in(upper_), {reinterpret_cast<const bool*>(periodic_.data()), nq, 1});
            evaluate(candidate.data(), target, trial, scratch);
            const double trial_energy = 0.5 * squared(trial.residual.data(), dim);
            ++steps;
            if (trial_energy < energy && (!clearance || clearance->keeps(candidate.data()))) {
                std::swap(current, trial);
                std::swap(q, candidate);
                energy = trial_energy;
                converged = within(current.residual);
                if (record) record->add(q, std::sqrt(2.0 * energy));
                scale = py_max(scale / LAMBDA_DOWN, LAMBDA_MIN);
            } else {
                scale *= LAMBDA_UP;
            }
            energies.push_back(energy);
            const Index count = static_cast<Index>(energies.size());
            const Index window = energy < NEAR_ENERGY ? NEAR_WINDOW : STALL_WINDOW;
            if (count > window && energy > STALL_RATIO * energies[count - 1 - window]) break;
        }
        return {std::move(q), energy, steps, converged};
    }

    // Bring start within the limits (wrapped, or clipped), descend from it, then from configurations drawn
    // uniformly within the limits (and clear, with a clearance) until one converges; with the exact errors
    // where it ends. Without a clear configuration in RESTART_DRAWS draws, the restarts end there.
    Solved solve(Vector start, const Target& target, Index max_iter, Index restarts, std::uint64_t seed,
                 bool keep_iterates, Clearance* clearance = nullptr) const {
        wrap(out(start), in(lower_), in(upper_), {reinterpret_cast<const bool*>(periodic_.data()), kinematics_->nq, 1});
        Random random(seed);
        Solved best;
        for (Index attempt = 0;; ++attempt) {
            std::optional<Vector> from = attempt == 0 ? std::move(start) : restart(random, clearance);
            if (!from) {
                best.restarts = attempt - 1;
                break;
            }
            Iterates iterates;
            Attempt outcome = descend(std::move(*from), target, max_iter, keep_iterates ? &iterates : nullptr,
                                      clearance);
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
        std::tie(best.position_error, best.rotation_error) = errors(best.attempt.q.data(), target);
        return best;
    }

    // The exact position error (m) and rotation angle error (rad, 0 for a point) at q.
    std::pair<double, double> errors(const double* q, const Target& target) const {
        Scratch scratch(kinematics_->nv);
        kinematics_->frame(q, scratch.placement, scratch.jacobian.data());
        const double* m = scratch.placement;
        const double* t = target.values;
        double offset[3];
        if (!target.pose) {
            for (int i = 0; i < 3; ++i) offset[i] = m[4 * i + 3] - t[i];
            return {std::sqrt(squared(offset, 3)), 0.0};
        }
        // T^{-1} = [R_T^T, -R_T^T p_T]: p_T = -R_T (R_T^T p_T), and R_T^T R_M is its rotation block times R_M's.
        for (int i = 0; i < 3; ++i)
            offset[i] = m[4 * i + 3] + (t[i] * t[3] + t[4 + i] * t[7] + t[8 + i] * t[11]);
        double relative[3][3];
        for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
                relative[i][j] = t[4 * i] * m[j] + t[4 * i + 1] * m[4 + j] + t[4 * i + 2] * m[8 + j];
        double w[3];
        log3([&relative](Index i, Index j) { return relative[i][j]; }, w);
        return {std::sqrt(squared(offset, 3)), std::sqrt(squared(w, 3))};
    }

    // A configuration drawn uniformly within the limits, as Robot.random_configuration: a tangent step uniform
    // in [-pi, pi] from the neutral configuration, then every bounded coordinate uniform between its limits.
    Vector random_configuration(Random& random) const {
        const Index nq = kinematics_->nq, nv = kinematics_->nv;
        Vector tangent(static_cast<size_t>(nv)), q(static_cast<size_t>(nq));
        for (Index v = 0; v < nv; ++v) tangent[v] = random.uniform(-PI, PI);
        kinematics_->integrate(kinematics_->neutral.data(), tangent.data(), q.data());
        for (Index i = 0; i < nq; ++i)
            if (std::isfinite(lower_[i]) && std::isfinite(upper_[i])) q[i] = random.uniform(lower_[i], upper_[i]);
        return q;
    }

  private:
    // A restart's configuration: the first draw the clearance accepts, if one of RESTART_DRAWS is.
    std::optional<Vector> restart(Random& random, Clearance* clearance) const {
        for (Index draw = 0; draw < RESTART_DRAWS; ++draw) {
            Vector q = random_configuration(random);
            if (!clearance || clearance->clear(q.data())) return q;
        }
        return std::nullopt;
    }

    // The frame's placement and world-aligned Jacobian, as FrameKinematics::frame writes them.
    struct Scratch {
        double placement[16];
        Vector jacobian;
        explicit Scratch(Index nv) : jacobian(static_cast<size_t>(6 * nv)) {}
    };

    static double squared(const double* x, Index n) {
        double acc = 0.0;
        for (Index i = 0; i < n; ++i) acc += x[i] * x[i];
        return acc;
    }

    static Strided<const double> in(const Vector& v) { return {v.data(), static_cast<Index>(v.size()), 1}; }
    static Strided<double> out(Vector& v) { return {v.data(), static_cast<Index>(v.size()), 1}; }

    // Both parts of the residual, linear and angular, within tol.
    bool within(const Vector& residual) const {
        const Index dim = static_cast<Index>(residual.size());
        return squared(residual.data(), 3) <= tol2_ && (dim == 3 || squared(residual.data() + 3, 3) <= tol2_);
    }

    void evaluate(const double* q, const Target& target, Evaluation& out, Scratch& scratch) const {
        const Index nv = kinematics_->nv;
        kinematics_->frame(q, scratch.placement, scratch.jacobian.data());
        if (target.pose) {
            pose_error({target.values, 4, 1}, {scratch.placement, 4, 1}, {scratch.jacobian.data(), nv, 1}, nv,
                       {out.residual.data(), 6, 1}, {out.jacobian.data.data(), nv, 1});
            return;
        }
        for (int i = 0; i < 3; ++i) {
            out.residual[i] = scratch.placement[4 * i + 3] - target.values[i];
            for (Index v = 0; v < nv; ++v) out.jacobian(i, v) = scratch.jacobian[i * nv + v];
        }
    }

    std::shared_ptr<FrameKinematics> kinematics_;
    Vector lower_, upper_;
    std::vector<Index> index_;
    std::vector<std::uint8_t> periodic_;
    double tol2_;
};

}  // namespace redik
