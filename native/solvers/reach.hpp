// Inverse kinematics: the reach phase (Levenberg-Marquardt with restarts) and the secondary walk.
//
// The documented home, with the algorithm, is redik/solvers/ik.py and redik/solvers/reach.py. Every trial
// step is a step of the compiled stack [primary] under the same limits as a solve (a position limit that
// wraps full-turn joints, then the user's, collisions included), at the trial's damping.
#pragma once

#include <cstdint>
#include <vector>

#include "stack.hpp"

namespace redik {

// SplitMix64 (Steele, Lea and Flood, OOPSLA 2014): the restarts' configurations from one 64-bit seed, the
// same on every platform.
class Random {
  public:
    explicit Random(std::uint64_t seed) : state_(seed) {}
    std::uint64_t next();
    // Uniform in [low, high), from the top 53 bits.
    double uniform(double low, double high);

  private:
    std::uint64_t state_;
};

// The accepted iterates of one attempt: configurations and residual norms.
struct Iterates {
    std::vector<Vector> q;
    std::vector<double> norms;
};

struct Attempt {
    Vector q;
    Vector residual;  // the primary's at q
    double energy = 0.0;
    Index steps = 0;
    bool converged = false;
};

struct Solved {
    Attempt attempt;   // the converged attempt, or the one with the lowest E
    Iterates iterates;  // its accepted iterates (when asked for)
    Index iterations = 0, restarts = 0;
    double position_error = 0.0, rotation_error = 0.0;  // m and rad (0 for a point)
};

// The secondary walk: predictor steps of the stack [primary, *secondary], corrected onto the primary.
struct Walk {
    Vector q;
    Index steps = 0;
    bool converged = false;
    std::vector<Vector> q_rows, cost_rows;
    std::vector<double> norm_rows;
};

// The two workspaces of a reach: the current iterate's and the trial's, which swap when a trial is accepted.
struct Workspaces {
    explicit Workspaces(const std::shared_ptr<const Definition>& definition) : first(definition), second(definition) {}
    void use(const std::shared_ptr<const Definition>& definition) {
        first.use(definition);
        second.use(definition);
    }
    Workspace first, second;
};

class Reach {
  public:
    // The primary's stack (one level, gain 1, the IK's limits) and the tolerance of both its parts.
    Reach(std::shared_ptr<const Definition> primary, double tol);
    const Definition& definition() const { return *definition_; }

    // One attempt from q (within the limits): until converged, stuck, or max_iter trial steps. The workspaces
    // (two of one stack: the iterate's and the trial's) step the primary, of any target.
    Attempt descend(Workspaces& workspaces, Vector q, Index max_iter, Iterates* record) const;
    // Bring start within the limits, descend from it, then from random configurations within them (that keep
    // every limit) until one converges; with the exact errors where it ends.
    Solved solve(Workspaces& workspaces, Vector start, Index max_iter, Index restarts, std::uint64_t seed,
                 bool keep_iterates) const;
    // The exact position error (m) and rotation angle error (rad, 0 for a point) at q, or of its residual.
    std::pair<double, double> errors(Workspace& workspace, const Vector& q) const;
    static std::pair<double, double> errors(const Vector& residual);
    // The secondary walk from q, where the primary is met: predictor steps of `walk` (the stack [primary,
    // *secondary] under the walk's limits), each corrected by descend.
    Walk serve(Workspaces& workspaces, Workspace& walk, Vector q, Index max_iter) const;

  private:
    bool within(const Vector& residual) const;
    Vector random_configuration(Random& random) const;

    std::shared_ptr<const Definition> definition_;
    double tol_;
};

// A configuration drawn as Robot.random_configuration draws: a tangent step uniform in [-pi, pi] from the
// neutral configuration, then every bounded coordinate uniform between its limits.
Vector random_configuration(const Robot& robot, Random& random);

}  // namespace redik
