// redik._native.solvers: a stack stepped at a configuration, runs of one problem, batches of many.
#include <nanobind/stl/optional.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/tuple.h>

#include "../core/bind.hpp"
#include "batch.hpp"
#include "shared.hpp"

namespace redik {

namespace {

Vector vector_of(const std::vector<double>& values) {
    return Eigen::Map<const Vector>(values.data(), static_cast<Index>(values.size()));
}

}  // namespace

void bind_solvers(nb::module_& m) {
    nb::enum_<Weighting>(m, "Weighting")
        .value("IDENTITY", Weighting::IDENTITY)
        .value("INERTIA", Weighting::INERTIA)
        .value("MATRIX", Weighting::MATRIX);

    // A step's record: its arrays are read-only views of it, made on access (a Step copies nothing).
    const auto view = [](auto member) {
        return [member](nb::handle self) { return numpy_read_only(member(*nb::inst_ptr<StepResult>(self)), self); };
    };
    nb::class_<StepResult>(m, "StepResult", "One step, and the task values it was taken from.")
        .def_prop_ro("increments", view([](const StepResult& s) -> const Matrix& { return s.resolved.increments; }),
                     "(k + 1, nv) the total increment, then each level's.")
        .def_prop_ro("residual_norms",
                     view([](const StepResult& s) -> const Vector& { return s.resolved.residual_norms; }))
        .def_prop_ro("costs", view([](const StepResult& s) -> const Vector& { return s.resolved.costs; }))
        .def_prop_ro("ranks", view([](const StepResult& s) -> const Eigen::VectorXi& { return s.resolved.ranks; }))
        .def_prop_ro("nullities",
                     view([](const StepResult& s) -> const Eigen::VectorXi& { return s.resolved.nullities; }))
        .def_prop_ro("stationarity",
                     view([](const StepResult& s) -> const Vector& { return s.resolved.stationarity; }))
        .def_prop_ro("saturated", view([](const StepResult& s) -> const Mask& { return s.resolved.saturated; }))
        .def_prop_ro("step_norm", [](const StepResult& s) { return s.resolved.step_norm; })
        .def_ro("scale", &StepResult::scale, "The fraction of the resolved step taken.")
        .def_ro("active", &StepResult::active, "The rows met as equalities, by the names of their bodies.")
        .def_ro("relaxed", &StepResult::relaxed, "The bounds the limits could not hold at this step.")
        .def_prop_ro("jacobians", view([](const StepResult& s) -> const Matrix& { return s.jacobians; }),
                     "(L, nv) the task Jacobians at q.")
        .def_prop_ro("residuals", view([](const StepResult& s) -> const Vector& { return s.residuals; }),
                     "(L,) the task residuals at q.");

    nb::class_<LineSearch>(m, "LineSearch", "The line search's constants (redik.LineSearch documents them).")
        .def(nb::init<>())
        .def_rw("armijo", &LineSearch::armijo)
        .def_rw("shrink", &LineSearch::shrink)
        .def_rw("min_step", &LineSearch::min_step)
        .def_rw("corrector_iter", &LineSearch::corrector_iter)
        .def_rw("stationarity", &LineSearch::stationarity)
        .def_rw("adapt", &LineSearch::adapt, "Whether the lower levels' damping adapts.");
    nb::class_<RunSettings>(m, "RunSettings", "How a run iterates and when it stops.")
        .def(nb::init<>())
        .def_rw("max_iter", &RunSettings::max_iter)
        .def_rw("tol", &RunSettings::tol)
        .def_rw("line_search", &RunSettings::line_search)
        .def_rw("search", &RunSettings::search, "The line search's constants, read when line_search is set.")
        .def_rw("record", &RunSettings::record);

    nb::class_<Outcome>(m, "Outcome", "How a run ended, with its history.")
        .def_ro("q", &Outcome::q)
        .def_ro("converged", &Outcome::converged)
        .def_ro("iterations", &Outcome::iterations)
        .def_ro("evaluations", &Outcome::evaluations)
        .def_ro("primary", &Outcome::primary)
        .def_ro("cost", &Outcome::cost)
        .def_prop_ro("history", [](const Outcome& o) {
            const History& h = o.history;
            const Index nq = o.q.size(), lower = h.costs.empty() ? 0 : h.costs[0].size();
            return std::make_tuple(rows_of(h.q, nq), vector_of(h.primary), rows_of(h.costs, lower), vector_of(h.step),
                                  rows_of(h.stationarity, lower));
        }, "(q (r + 1, nq), primary (r + 1,), level costs (r + 1, k - 1), step (r + 1,), stationarity).");

    nb::class_<SharedStack>(m, "Stack", "A priority stack, stepped by one caller at a time.")
        .def(nb::new_([](std::shared_ptr<const Robot> robot, std::vector<TaskPtr> tasks, const Resolution& resolution,
                         Weighting weighting, const Matrix& matrix, std::vector<LimitPtr> limits) {
            auto definition = std::make_shared<Definition>();
            *definition = {std::move(robot), std::move(tasks), resolution, weighting, matrix, std::move(limits)};
            definition->check();
            return std::make_shared<SharedStack>(definition);
        }), "robot"_a, "tasks"_a, "resolution"_a, "weighting"_a, "matrix"_a, "limits"_a)
        .def_prop_ro("compiled", [](const SharedStack& s) { return s.definition()->compiled(); },
                     "Whether every task and limit is compiled (no Python in a step).")
        .def("step", &SharedStack::step, "q"_a, "previous"_a = nb::none(), "feedforward"_a = nb::none(),
             "The step at q; previous (nv,) the last increment (None: at rest); feedforward (L,) a tracking term.")
        .def("run", &SharedStack::run, "q0"_a, "settings"_a, "One problem from q0 to its end.")
        .def("integrate", &SharedStack::integrate, "q"_a, "dq"_a, "q (+) dq, brought back within every limit.")
        .def("check_start", &SharedStack::check_start, "q"_a, "Raise if a run may not start at q (collision margins).")
        .def("with_primary", [](const SharedStack& s, TaskPtr primary) {
            return std::make_shared<SharedStack>(s.definition()->with_primary(std::move(primary)));
        }, "primary"_a, "The same stack with another primary task.");

    m.def("run_batch", [](const SharedStack& stack, const std::vector<Vector>& starts, const RunSettings& settings,
                          const std::vector<TaskPtr>& primaries) {
        const auto& definition = stack.definition();
        require(primaries.empty() || primaries.size() == starts.size(), "one primary per problem, or none");
        for (const Vector& start : starts) require(start.size() == definition->robot->nq(), "starts (n, nq)");
        std::vector<std::shared_ptr<const Definition>> definitions;
        for (const TaskPtr& primary : primaries) definitions.push_back(definition->with_primary(primary));
        if (definitions.empty()) definitions.push_back(definition);
        nb::gil_scoped_release release;
        return run_batch(definitions, starts, settings);
    }, "stack"_a, "starts"_a, "settings"_a, "primaries"_a = std::vector<TaskPtr>(),
          "run() of every problem from its start, shared out over threads; primaries (one per problem, "
          "optional) stand in for the stack's primary task.");
    m.def("set_threads", &set_threads, "threads"_a, "Run batches on at most this many threads (0: one per core).");
    m.def("thread_count", &thread_count, "How many threads a batch runs on.");
}

}  // namespace redik
