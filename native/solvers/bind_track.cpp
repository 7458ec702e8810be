// redik._native.solvers, continued: the controller, which tracks trajectories at a fixed period.
#include <nanobind/stl/pair.h>
#include <nanobind/stl/tuple.h>

#include "../core/bind.hpp"
#include "controller.hpp"
#include "shared.hpp"

namespace redik {

void bind_track(nb::module_& m) {
    nb::class_<Controller>(m, "Controller", "Resolved-rate tracking of a stack's followed levels at a fixed period.")
        .def(nb::new_([](const SharedStack& stack, double dt, std::vector<std::pair<Index, TrajectoryPtr>> followed) {
            std::vector<Followed> list;
            for (auto& [level, trajectory] : followed) list.push_back({level, std::move(trajectory)});
            return std::make_shared<Controller>(stack.definition(), dt, std::move(list));
        }), "stack"_a, "dt"_a, "followed"_a, "followed: (level, trajectory) pairs.")
        .def("update", [](Controller& c, const Vector& q, double t) {
            require(q.size() == c.nq(), "q must be (nq,)");
            nb::gil_scoped_release release;
            return c.update(q, t);
        }, "q"_a, "t"_a, "The step at q and time t, the followed targets moved to their trajectories at t.")
        .def("reset", [](Controller& c) {
            nb::gil_scoped_release release;  // an update holding the turn may be waiting for the GIL
            c.reset();
        }, "Forget the previous increment: the next update starts at rest.")
        .def("track", [](Controller& c, const Vector& q0, double start, Index steps) {
            require(q0.size() == c.nq() && steps >= 0, "q0 (nq,) and steps >= 0");
            Tracked out;
            {
                nb::gil_scoped_release release;
                out = c.track(q0, start, steps);
            }
            return std::make_tuple(out.q, out.dq, out.errors, out.costs, out.saturated);
        }, "q0"_a, "start"_a, "steps"_a, "Updates at start + k dt: (q (n + 1, nq), dq, errors, costs, saturated).");
}

}  // namespace redik
