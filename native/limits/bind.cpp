// redik._native.limits: the built-in limits, compiled, and the bridge to limits written in Python.
#include <nanobind/stl/function.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/tuple.h>

#include <cmath>
#include <limits>

#include "../core/bind.hpp"
#include "collisions.hpp"
#include "joints.hpp"
#include "python.hpp"

namespace redik {

struct PythonLimit::Callbacks {
    nb::object owner, bridge;
};

PythonLimit::PythonLimit(std::shared_ptr<const Robot> robot, std::string name, std::shared_ptr<Callbacks> callbacks)
    : Limit(std::move(name)), robot_(std::move(robot)), callbacks_(std::move(callbacks)) {}

PythonLimit::~PythonLimit() {
    if (callbacks_.use_count() == 1 && Py_IsInitialized()) {
        nb::gil_scoped_acquire gil;
        callbacks_.reset();
    }
}

namespace {

nb::object borrowed(Kinematics& kinematics) { return nb::cast(&kinematics, nb::rv_policy::reference); }

// A NumPy view of an Eigen vector, for the Python side to write into.
NumPy<double> view(Vector& v) { return numpy_view(v.data(), {static_cast<size_t>(v.size())}); }

}  // namespace

void PythonLimit::bound(Kinematics& kinematics, const Vector& previous, Box& box, Report&) const {
    nb::gil_scoped_acquire gil;
    callbacks_->bridge.attr("bound")(callbacks_->owner, borrowed(kinematics), view(box.lower), view(box.upper), Vector(previous));
    const double inf = std::numeric_limits<double>::infinity();
    for (Index v = 0; v < box.lower.size(); ++v)
        // [inf, inf] and [-inf, -inf] hold no finite step: empty too.
        require(!std::isnan(box.lower[v]) && !std::isnan(box.upper[v]) && box.lower[v] <= box.upper[v] &&
                    box.lower[v] != inf && box.upper[v] != -inf,
                name() + ".bound left the box of joint coordinate " + std::to_string(v) + " empty or NaN: [" +
                    std::to_string(box.lower[v]) + ", " + std::to_string(box.upper[v]) +
                    "]; a limit narrows the box to a non-empty interval");
}

void PythonLimit::rows(Kinematics& kinematics, RowsBuilder& rows, LimitState*) const {
    nb::gil_scoped_acquire gil;
    const nb::object out = callbacks_->bridge.attr("rows")(callbacks_->owner, borrowed(kinematics));
    if (out.is_none()) return;
    const auto parts = nb::cast<std::tuple<Matrix, Vector, std::vector<std::pair<std::string, std::string>>>>(out);
    const Matrix& matrix = std::get<0>(parts);
    const Vector& bounds = std::get<1>(parts);
    const auto& names = std::get<2>(parts);
    const Index count = bounds.size();
    require(matrix.rows() == count && (count == 0 || matrix.cols() == robot_->nv()) &&
                static_cast<Index>(names.size()) == count,
            name() + ".inequalities must give matrix (r, nv), lower (r,) and r names; got matrix (" +
                std::to_string(matrix.rows()) + ", " + std::to_string(matrix.cols()) + "), lower (" +
                std::to_string(count) + ",), " + std::to_string(names.size()) + " names");
    require(matrix.allFinite() && bounds.allFinite(), name() + ".inequalities gave rows holding NaN or inf");
    if (count > 0) rows.append(matrix, bounds, names);
}

double PythonLimit::admit(Kinematics& kinematics, const Vector& dq, const Landing& landing, LimitState*) const {
    nb::gil_scoped_acquire gil;
    auto python_landing = [&landing](double fraction) { return Vector(landing(fraction)); };
    const nb::object out = callbacks_->bridge.attr("admit")(callbacks_->owner, borrowed(kinematics), Vector(dq),
                                             nb::cpp_function(python_landing));
    require(nb::isinstance<nb::float_>(out) || nb::isinstance<nb::int_>(out),
            name() + ".admit must return a fraction in [0, 1], got " + nb::cast<std::string>(nb::repr(out)));
    const double fraction = nb::cast<double>(out);
    require(fraction >= 0.0 && fraction <= 1.0,
            name() + ".admit must return a fraction in [0, 1], got " + std::to_string(fraction));
    return fraction;
}

void PythonLimit::project(const Vector&, VectorRef q) const {
    nb::gil_scoped_acquire gil;
    Vector moved = q;
    callbacks_->bridge.attr("project")(callbacks_->owner, view(moved));
    require(moved.allFinite(), name() + ".project left q holding NaN or inf");
    q = moved;
}

void bind_limits(nb::module_& m) {
    nb::class_<Limit>(m, "Limit", "A compiled limit: a box, rows and a guard on each step.")
        .def_prop_ro("name", &Limit::name)
        .def_prop_ro("compiled", &Limit::compiled)
        .def("bound", [](const Limit& limit, Kinematics& kinematics, NumPy<double> lower, NumPy<double> upper,
                         const Vector& previous) {
            const Index nv = kinematics.robot().nv();
            require(lower.ndim() == 1 && upper.ndim() == 1 && static_cast<Index>(lower.shape(0)) == nv &&
                        static_cast<Index>(upper.shape(0)) == nv && previous.size() == nv,
                    "lower, upper and previous must be (nv,)");
            auto low = lower.view<double, nb::ndim<1>>();
            auto high = upper.view<double, nb::ndim<1>>();
            Box box{Vector(nv), Vector(nv)};
            for (Index v = 0; v < nv; ++v) {
                box.lower[v] = low(v);
                box.upper[v] = high(v);
            }
            Report report;
            limit.bound(kinematics, previous, box, report);
            for (Index v = 0; v < nv; ++v) {
                low(v) = box.lower[v];
                high(v) = box.upper[v];
            }
            return report.relaxed;
        }, "kinematics"_a, "lower"_a, "upper"_a, "previous"_a,
             "Narrow the box lower <= dq <= upper (nv,) in place; returns what it could not hold.")
        .def("rows", [](const Limit& limit, Kinematics& kinematics) {
            RowsBuilder rows;
            rows.clear(kinematics.robot().nv());
            const std::unique_ptr<LimitState> state = limit.state();
            limit.rows(kinematics, rows, state.get());
            return std::make_tuple(rows.rows.matrix, rows.rows.bounds, rows.names);
        }, "kinematics"_a, "The rows (G (r, nv), h (r,), names) that the limit puts on a step at the pass's q.")
        .def("admit", [](const Limit& limit, Kinematics& kinematics, const Vector& dq, nb::object landing) {
            require(dq.size() == kinematics.robot().nv(), "dq must be (nv,)");
            const std::unique_ptr<LimitState> state = limit.state();
            Vector reached;
            const Landing lands = [&](double fraction) -> const Vector& {
                reached = nb::cast<Vector>(landing(fraction));
                return reached;
            };
            return limit.admit(kinematics, dq, lands, state.get());
        }, "kinematics"_a, "dq"_a, "landing"_a,
             "The fraction of the step dq at the pass's q that the limit admits; landing(f) is where f of it leads.")
        .def("check_start", [](const Limit& limit, Kinematics& kinematics) {
            const std::unique_ptr<LimitState> state = limit.state();
            limit.check_start(kinematics, state.get());
        }, "kinematics"_a, "Raise if a run may not start at the pass's q.");
    nb::class_<PositionLimit, Limit>(m, "PositionLimit", "robot.lower <= q (+) dq <= robot.upper.")
        .def(nb::new_([](std::shared_ptr<const Robot> robot, bool wrap) {
            return std::make_shared<PositionLimit>(robot, wrap);
        }), "robot"_a, "wrap"_a = false, "wrap: full-turn revolute joints wrapped by whole turns, not bounded.");
    m.def("wrap", [](const Robot& robot, const Vector& q) {
        require(q.size() == robot.nq(), "q must be (nq,)");
        Vector out = q;
        wrap(out, robot);
        return out;
    }, "robot"_a, "q"_a, "q brought within the limits: by whole turns where periodic, else by clipping.");
    nb::class_<VelocityLimit, Limit>(m, "VelocityLimit", "|dq| <= v dt, and |dq - previous| <= a dt^2.")
        .def(nb::new_([](std::shared_ptr<const Robot> robot, double dt, const Vector& velocity, const Vector& acceleration) {
            return std::make_shared<VelocityLimit>(robot, dt, velocity, acceleration);
        }), "robot"_a, "dt"_a, "velocity"_a, "acceleration"_a, "acceleration (0,): none.")
        .def_prop_ro("dt", &VelocityLimit::dt)
        .def_prop_ro("velocity", &VelocityLimit::velocity)
        .def_prop_ro("acceleration", &VelocityLimit::acceleration);
    nb::class_<CollisionLimit, Limit>(m, "Collisions", "The velocity damper on every pair of a collision World.")
        .def(nb::new_([](std::shared_ptr<const World> world, double margin, double influence, double xi,
                         bool allow_start_in_collision) {
            return std::make_shared<CollisionLimit>(world, margin, influence, xi, allow_start_in_collision);
        }), "world"_a, "margin"_a, "influence"_a, "xi"_a, "allow_start_in_collision"_a)
        .def_prop_ro_static("HALVINGS", [](nb::handle) { return CollisionLimit::HALVINGS; });
    nb::class_<PythonLimit, Limit>(m, "PythonLimit", "A limit written in Python, called back with the GIL.")
        .def(nb::new_([](std::shared_ptr<const Robot> robot, std::string name, nb::object owner, nb::object bridge) {
            auto callbacks = std::make_shared<PythonLimit::Callbacks>();
            *callbacks = {std::move(owner), std::move(bridge)};
            return std::make_shared<PythonLimit>(robot, std::move(name), std::move(callbacks));
        }), "robot"_a, "name"_a, "owner"_a, "bridge"_a,
             "The bridge's methods take the owner first: bound(owner, kinematics, lower, upper, previous), "
             "rows(owner, kinematics) -> (matrix, lower, names) or None, admit(owner, kinematics, dq, landing) -> "
             "fraction, project(owner, q).");
}

}  // namespace redik
