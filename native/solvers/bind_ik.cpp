// redik._native.solvers, continued: the reach phase of IK and its secondary walk, one target or many.
#include <nanobind/stl/optional.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/tuple.h>

#include <mutex>

#include "../core/bind.hpp"
#include "../limits/joints.hpp"
#include "../model/lie.hpp"
#include "batch.hpp"
#include "reach.hpp"
#include "shared.hpp"

namespace redik {

namespace {

// The reach phase as Python holds it: its definition, and a pair of workspaces callers take turns in.
class Ik {
  public:
    Ik(TaskPtr primary, std::vector<LimitPtr> limits, double tol) {
        auto definition = std::make_shared<Definition>();
        definition->robot = primary->shared_robot();
        const Index dim = primary->dim();
        definition->tasks = {std::move(primary)};
        definition->resolution = Resolution{{dim}, Vector::Ones(dim), Vector::Ones(1), BEST, Matrix(), 0.0, 1e-10};
        definition->limits.push_back(std::make_shared<PositionLimit>(definition->robot, true));
        for (LimitPtr& limit : limits) definition->limits.push_back(std::move(limit));
        definition->check();
        reach_ = std::make_unique<Reach>(definition, tol);
        definition_ = definition;
    }

    const Reach& reach() const { return *reach_; }
    const std::shared_ptr<const Definition>& definition() const { return definition_; }

    template <class Work>
    auto with_workspaces(Work&& work) {
        nb::gil_scoped_release release;
        std::lock_guard<std::mutex> turn(mutex_);
        if (!workspaces_) workspaces_ = std::make_unique<Workspaces>(definition_);
        return work(*workspaces_);
    }

    void check_q(const Vector& q) const { require(q.size() == definition_->robot->nq(), "q must be (nq,)"); }

  private:
    std::shared_ptr<const Definition> definition_;
    std::unique_ptr<Reach> reach_;
    std::unique_ptr<Workspaces> workspaces_;
    std::mutex mutex_;
};

auto solved_tuple(Solved&& solved, Index nq) {
    Attempt& a = solved.attempt;
    return std::make_tuple(a.q, a.converged, rows_of(solved.iterates.q, nq),
                          Eigen::Map<const Vector>(solved.iterates.norms.data(),
                                                   static_cast<Index>(solved.iterates.norms.size())).eval(),
                          solved.iterations, solved.restarts, solved.position_error, solved.rotation_error);
}

// A copy of the primary with a target: a point (3) or a placement (4, 4).
TaskPtr aimed(const Task& primary, const Matrix& target) {
    TaskPtr task = primary.clone();
    Sample sample;
    if (target.rows() == 4 && target.cols() == 4) {
        sample.placed = true;
        require(rigid(target, sample.placement), "a target must be a finite rigid transform (4, 4)");
    } else {
        require(target.size() == 3, "a target is a point (3,) or a placement (4, 4)");
        sample.point = Eigen::Map<const Vector>(target.data(), 3);
    }
    task->follow(sample);
    return task;
}

// The budgets of a reach, and where a batch of them runs.
struct ReachSettings {
    Index max_iter = 100;
    Index restarts = 200;
    int threads = 0;  // a batch's threads; 0: thread_count()
};

}  // namespace

void bind_ik(nb::module_& m) {
    nb::class_<ReachSettings>(m, "ReachSettings", "The budgets of a reach phase, and a batch's threads.")
        .def(nb::init<>())
        .def_rw("max_iter", &ReachSettings::max_iter, "Trial steps per attempt.")
        .def_rw("restarts", &ReachSettings::restarts, "Random restarts allowed.")
        .def_rw("threads", &ReachSettings::threads, "Threads of a batch (0: as many as set_threads allows).");

    nb::class_<Ik>(m, "Reach", "The reach phase of IK on one frame's pose or point task, under the IK's limits.")
        .def(nb::init<TaskPtr, std::vector<LimitPtr>, double>(), "primary"_a, "limits"_a, "tol"_a,
             "The primary (a compiled pose or point task) and the limits beyond the position limits, which are "
             "always kept, full-turn joints wrapped.")
        .def("solve", [](Ik& ik, const Vector& q, const ReachSettings& settings, std::uint64_t seed) {
            ik.check_q(q);
            Solved solved = ik.with_workspaces([&](Workspaces& w) {
                return ik.reach().solve(w, q, settings.max_iter, settings.restarts, seed, true);
            });
            return solved_tuple(std::move(solved), q.size());
        }, "q"_a, "settings"_a, "seed"_a,
             "(q, converged, iterates (k, nq), their residual norms (k,), iterations, restarts, position error, "
             "rotation error) of the attempts from q, then from random configurations drawn from seed.")
        .def("descend", [](Ik& ik, const Vector& q, Index max_iter) {
            ik.check_q(q);
            Iterates iterates;
            Attempt attempt = ik.with_workspaces([&](Workspaces& w) {
                return ik.reach().descend(w, q, max_iter, &iterates);
            });
            return std::make_tuple(attempt.q, attempt.energy, attempt.steps, attempt.converged,
                                  rows_of(iterates.q, q.size()));
        }, "q"_a, "max_iter"_a, "One attempt from q: (q, E, trial steps, converged, accepted iterates).")
        .def("errors", [](Ik& ik, const Vector& q) {
            ik.check_q(q);
            return ik.with_workspaces([&](Workspaces& w) { return ik.reach().errors(w.first, q); });
        }, "q"_a, "The exact position error (m) and rotation angle error (rad, 0 for a point) at q.")
        .def("serve", [](Ik& ik, const SharedStack& walk, const Vector& q, Index max_iter) {
            ik.check_q(q);
            Walk out = ik.with_workspaces([&](Workspaces& w) {
                Workspace stepping(walk.definition());
                return ik.reach().serve(w, stepping, q, max_iter);
            });
            const Index lower = out.cost_rows.empty() ? 0 : out.cost_rows[0].size();
            return std::make_tuple(out.q, out.steps, out.converged, rows_of(out.q_rows, q.size()),
                                  Eigen::Map<const Vector>(out.norm_rows.data(),
                                                           static_cast<Index>(out.norm_rows.size())).eval(),
                                  rows_of(out.cost_rows, lower));
        }, "walk"_a, "q"_a, "max_iter"_a,
             "The secondary walk from q: (q, steps, converged, accepted iterates, their primary residual norms, "
             "their lower-level costs).")
        .def("solve_batch", [](Ik& ik, const std::vector<Vector>& starts, const std::vector<Matrix>& targets,
                               const std::vector<std::uint64_t>& seeds, const ReachSettings& settings) {
            const Index count = static_cast<Index>(starts.size()), nq = ik.definition()->robot->nq();
            require(static_cast<Index>(targets.size()) == count && static_cast<Index>(seeds.size()) == count,
                    "one target and one seed per start");
            for (const Vector& start : starts) ik.check_q(start);
            std::vector<std::shared_ptr<const Definition>> aimed_definitions;
            for (const Matrix& target : targets)
                aimed_definitions.push_back(ik.definition()->with_primary(aimed(*ik.definition()->tasks[0], target)));
            Matrix q(count, nq);
            Vector position(count), rotation(count);
            Eigen::VectorXi iterations(count), used(count);
            Eigen::Matrix<bool, Eigen::Dynamic, 1> converged(count);
            {
                nb::gil_scoped_release release;
                const int threads = ik.definition()->compiled() ? (settings.threads > 0 ? settings.threads : thread_count()) : 1;
                std::vector<std::unique_ptr<Workspaces>> pairs(static_cast<size_t>(threads));
                share_out(count, threads, [&](Index b, int thread) {
                    const auto& definition = aimed_definitions[static_cast<size_t>(b)];
                    auto& pair = pairs[static_cast<size_t>(thread)];
                    if (!pair)
                        pair = std::make_unique<Workspaces>(definition);
                    else
                        pair->use(definition);
                    const Solved solved = ik.reach().solve(*pair, starts[static_cast<size_t>(b)], settings.max_iter,
                                                           settings.restarts, seeds[static_cast<size_t>(b)], false);
                    q.row(b) = solved.attempt.q.transpose();
                    converged[b] = solved.attempt.converged;
                    iterations[b] = static_cast<int>(solved.iterations);
                    used[b] = static_cast<int>(solved.restarts);
                    position[b] = solved.position_error;
                    rotation[b] = solved.rotation_error;
                });
            }
            return std::make_tuple(q, converged, iterations, used, position, rotation);
        }, "starts"_a, "targets"_a, "seeds"_a, "settings"_a,
             "solve() of every start towards its target (a point (3,) or a placement (4, 4)), shared out over "
             "threads without the GIL, no iterates kept: (q (n, nq), converged, iterations, restarts, position "
             "errors, rotation errors).");
}

}  // namespace redik
