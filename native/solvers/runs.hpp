// How one problem iterates: the paper's fixed-gain iteration, eq. (35), or a line search along its step.
//
// The documented home, with the algorithms, is redik/solvers/runs.py.
#pragma once

#include <vector>

#include "stack.hpp"

namespace redik {

struct LineSearch {
    double armijo = 1e-4;
    double shrink = 0.5;
    double min_step = 1e-8;
    Index corrector_iter = 10;
    double stationarity = 1e-6;
    // A damping of the step that adapts (a Levenberg-Marquardt rule): it falls after a full step and rises
    // after a shortened one, so that it grows where J_S Z is nearly singular and the step would crawl.
    bool adapt = true;
};

struct RunSettings {
    Index max_iter = 1000;
    double tol = 1e-10;
    bool line_search = false;
    LineSearch search;
    bool record = true;  // keep the history of every iterate
};

// What the solver saw at every iterate q^0 .. q^r.
struct History {
    std::vector<Vector> q;
    std::vector<double> primary, step;
    std::vector<Vector> costs, stationarity;  // the lower levels'
    void add(const Vector& at, const StepResult& reply);
};

struct Outcome {
    Vector q;
    bool converged = false;
    Index iterations = 0, evaluations = 0;
    double primary = 0.0, cost = 0.0;
    History history;
};

// One problem from q0 to its end, in the workspace.
Outcome run(Workspace& workspace, const Vector& q0, const RunSettings& settings);

}  // namespace redik
