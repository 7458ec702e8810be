// The limit interface: one protocol for every constraint on a step.
//
// The documented home is redik/limits/base.py. Each step asks every limit, in order, to narrow the
// box of joint increments (bound), to add rows G dq >= h (rows), then, once the step is resolved, what
// fraction of it may be taken (admit); each new configuration is then brought back within it (project).
// A limit that cannot hold what it asks for at a configuration says so (Report), and the step reports it.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "../model/kinematics.hpp"
#include "../resolve/resolution.hpp"

namespace redik {

// What the limits of one step could not hold, by name ("acceleration limit of panda_joint4").
struct Report {
    std::vector<std::string> relaxed;
};

// Rows G dq >= h as the limits add them, each with the names of the two bodies it keeps apart.
struct RowsBuilder {
    Rows rows;
    std::vector<std::pair<std::string, std::string>> names;
    void clear(Index nv) {
        rows.matrix.resize(0, nv);
        rows.bounds.resize(0);
        names.clear();
    }
    void append(const Matrix& matrix, const Vector& bounds, std::vector<std::pair<std::string, std::string>> labels);
};

// Where the fraction f of the step leads, brought back within the limits.
using Landing = std::function<const Vector&(double)>;

// Per-run state of a limit: what a run may keep from one call to the next (the collision distances).
struct LimitState {
    virtual ~LimitState() = default;
};

class Limit {
  public:
    explicit Limit(std::string name) : name_(std::move(name)) {}
    virtual ~Limit() = default;
    const std::string& name() const { return name_; }

    // Narrow the box (nv) in place to what this limit allows at q, `previous` being the last step's increment
    // (zero when none is known: a run starts at rest).
    virtual void bound(Kinematics& kinematics, const Vector& previous, Box& box, Report& report) const;
    // Append this limit's rows at q.
    virtual void rows(Kinematics& kinematics, RowsBuilder& rows, LimitState* state) const;
    // The fraction in [0, 1] of the resolved step dq that may be taken (after rows() at the same q).
    virtual double admit(Kinematics& kinematics, const Vector& dq, const Landing& landing, LimitState* state) const;
    // Bring a configuration reached from `from` back within the limit, in place (rounding only).
    virtual void project(const Vector& from, VectorRef q) const;
    // Check that a run may start at q (a start closer than a collision margin, say); throws.
    virtual void check_start(Kinematics& kinematics, LimitState* state) const;
    // Whether q keeps the limit, so that a run may start there (the reach phase's restarts draw until one does).
    virtual bool clear(Kinematics& kinematics, LimitState* state) const;
    virtual std::unique_ptr<LimitState> state() const { return nullptr; }
    // Whether it may run on several threads at once, without the GIL.
    virtual bool compiled() const { return true; }

  private:
    std::string name_;
};

using LimitPtr = std::shared_ptr<const Limit>;

// Intersect [box.lower, box.upper] with [low, high] for the tangent coordinate v, never emptying it: where
// the two do not meet, the joint is held at the end of the box nearest to [low, high], and false is returned.
bool narrow(Box& box, Index v, double low, double high);

}  // namespace redik
