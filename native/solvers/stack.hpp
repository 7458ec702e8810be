// A priority stack, and one step of it at a configuration: kinematics -> tasks -> limits -> resolve -> guards.
//
// The documented home is redik/solvers/stack.py. A Definition is immutable and may be shared by threads;
// each thread steps it in a Workspace of its own (its kinematics, buffers and limit states).
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "../limits/limit.hpp"
#include "../resolve/resolve.hpp"
#include "../tasks/task.hpp"

namespace redik {

enum class Weighting : int { IDENTITY = 0, INERTIA = 1, MATRIX = 2 };

struct Definition {
    std::shared_ptr<const Robot> robot;
    std::vector<TaskPtr> tasks;
    Resolution resolution;  // its weighting is set at each step from `weighting`
    Weighting weighting = Weighting::IDENTITY;
    Matrix matrix;  // A, for Weighting::MATRIX
    std::vector<LimitPtr> limits;

    // Checks the tasks against the resolution and the robot; throws InvalidInput.
    void check() const;
    // Whether every task and limit runs without the GIL, so that runs may share out over threads.
    bool compiled() const;
    // The same stack with another primary (a batch problem's own target).
    std::shared_ptr<Definition> with_primary(TaskPtr primary) const;
};

// One step, and what it was taken from.
struct StepResult {
    Resolved resolved;
    double scale = 1.0;  // the fraction of the resolved step taken: the guards' and a conflict's
    std::vector<std::pair<std::string, std::string>> active;  // the rows met as equalities, by their bodies
    std::vector<std::string> relaxed;  // the bounds the limits could not hold at this step
    Matrix jacobians;  // (L, nv) the task Jacobians at q
    Vector residuals;  // (L,) the task residuals at q
};

class Workspace {
  public:
    explicit Workspace(std::shared_ptr<const Definition> definition);
    const Definition& definition() const { return *definition_; }
    // Step another definition of the same robot from now on (a batch's next problem).
    void use(std::shared_ptr<const Definition> definition);

    // The step at q, `previous` the last increment (zero: at rest), `feedforward` (L) a tracking law's term.
    const StepResult& step(const Vector& q, const Vector& previous, const Vector* feedforward = nullptr);
    // The tasks' residuals and Jacobians at q, nothing else.
    const StepResult& values(const Vector& q);
    // A step in two halves, for a loop that evaluates a configuration before it knows how to step from it:
    // the kinematics, the tasks and the limits' box and rows at q, then their resolution, with another
    // damping than the stack's if given (the Levenberg-Marquardt trials of the reach phase).
    const StepResult& prepare(const Vector& q, const Vector& previous);
    const StepResult& resolve_prepared(const Vector* feedforward, double damping);
    // A Levenberg-Marquardt trial of the reach phase from what prepare() readied, at damping > 0: for a one-level
    // stack under a box and no rows, the damped least-squares step within the box by its normal equations
    // (DampedStep, which allocates nothing), else resolve_prepared(); the guards either way. It fills the
    // increments, the step norm and the limits' reports, not the ranks, nullities or stationarity.
    const StepResult& trial(double damping);
    // The primary alone, resolved at gain 1 (a Gauss-Newton step on it), without limits: a line search's corrector.
    const StepResult& correct(const Vector& q);
    // q (+) dq, brought back within every limit (rounding only).
    Vector integrate(const Vector& q, const Vector& dq);
    void integrate(const Vector& q, const Vector& dq, Vector& out);
    // Check that a run may start at q (collision margins); throws CollisionError.
    void check_start(const Vector& q);
    // Whether q keeps every limit (every collision pair at its margin).
    bool clear(const Vector& q);
    Kinematics& kinematics() { return kinematics_; }
    const StepResult& last() const { return result_; }

  private:
    void evaluate(const Vector& q, Index levels);
    void prepare_with(const Vector& q, const Vector& previous, Resolution& resolution);
    const StepResult& resolve_with(const Vector* feedforward, Resolution& resolution);
    // The limits' reports and guards on the step just resolved, from q_.
    const StepResult& guarded();
    [[noreturn]] void not_finite(const Vector& q) const;

    std::shared_ptr<const Definition> definition_;
    Kinematics kinematics_;
    Resolution resolution_, corrector_;
    std::vector<std::unique_ptr<LimitState>> states_;
    StepResult result_;
    Box box_;
    RowsBuilder rows_;
    Report report_;
    Vector landing_, q_, direction_;
    Resolution* prepared_ = nullptr;  // the resolution that prepare() readied, resolve_prepared() uses
    std::unique_ptr<DampedStep> damped_;  // trial()'s scratch, made at its first use
    Vector trial_step_;
};

}  // namespace redik
