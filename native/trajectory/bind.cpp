// redik._native.trajectory: trajectories, compiled or written in Python, that a controller tracks.
#include <nanobind/stl/optional.h>
#include <nanobind/stl/pair.h>
#include <nanobind/stl/tuple.h>

#include "../core/bind.hpp"
#include "../model/lie.hpp"
#include "trajectory.hpp"

namespace redik {

namespace {

// A trajectory written in Python (any callable t -> (target, velocity)), called back with the GIL through a
// bridge that checks its answer and returns (placed, target, velocity).
class PythonTrajectory final : public Trajectory {
  public:
    PythonTrajectory(nb::object source, nb::object bridge, double start, double end)
        : Trajectory(start, end), source_(std::move(source)), bridge_(std::move(bridge)) {}
    ~PythonTrajectory() override {
        if (Py_IsInitialized()) {
            nb::gil_scoped_acquire gil;
            source_.reset();
            bridge_.reset();
        }
    }
    Sample sample(double t) const override {
        nb::gil_scoped_acquire gil;
        const auto [placed, target, velocity] = nb::cast<std::tuple<bool, Matrix, Vector>>(bridge_(source_, t));
        Sample out;
        out.placed = placed;
        if (placed)
            require(rigid(target, out.placement), "the trajectory's placement is no rigid transform");
        else
            out.point = Eigen::Map<const Vector>(target.data(), target.size());
        out.velocity = velocity;
        return out;
    }
    bool compiled() const override { return false; }

  private:
    nb::object source_, bridge_;
};

auto sample_tuple(const Sample& s) {
    if (s.placed) return std::make_tuple(true, Matrix(s.placement.homogeneous()), s.velocity);
    return std::make_tuple(false, Matrix(s.point), s.velocity);
}

std::vector<Placement> placements_of(const std::vector<Matrix4>& matrices) {
    std::vector<Placement> out;
    for (const Matrix4& m : matrices) {
        Placement p;
        require(rigid(m, p), "waypoints must be finite rigid transforms (4, 4)");
        out.push_back(p);
    }
    return out;
}

}  // namespace

void bind_trajectory(nb::module_& m) {
    nb::class_<Trajectory>(m, "Trajectory", "A target and its velocity at each time of a span.")
        .def("sample", [](const Trajectory& t, double time) { return sample_tuple(t.at(time)); }, "t"_a,
             "(placed, target, velocity) at t: a placement (4, 4) or a point, and its velocity.")
        .def_prop_ro("span", [](const Trajectory& t) { return std::make_pair(t.start(), t.end()); })
        .def_rw("name", &Trajectory::name, "How errors call it.");
    nb::class_<Waypoints, Trajectory>(m, "Waypoints", "Through points at times, at rest at each.")
        .def(nb::new_([](const std::vector<Vector>& points, const std::vector<double>& times, bool linear) {
            return std::make_shared<Waypoints>(points, times, linear);
        }), "points"_a, "times"_a, "linear"_a)
        .def_static("placements", [](const std::vector<Matrix4>& placements, const std::vector<double>& times,
                                     bool linear) {
            return std::make_shared<Waypoints>(placements_of(placements), times, linear);
        }, "placements"_a, "times"_a, "linear"_a, "Through placements, along constant-twist screw motions.");
    nb::class_<Circle, Trajectory>(m, "Circle", "A point going round a circle, or a placement of fixed orientation.")
        .def(nb::new_([](const Vector3& center, double radius, double period, const Eigen::Matrix<double, 2, 3>& axes,
                         std::tuple<double, double, double> timing, std::optional<Matrix3> orientation) {
            const auto [phase, start, end] = timing;
            return std::make_shared<Circle>(CirclePath{center, radius, axes, period, phase}, start, end,
                                            orientation ? &*orientation : nullptr);
        }), "center"_a, "radius"_a, "period"_a, "axes"_a, "timing"_a, "orientation"_a = nb::none(),
             "axes (2, 3): the circle's plane; timing: (phase, start, end); orientation: a placement's, else a point.");
    nb::class_<PythonTrajectory, Trajectory>(m, "PythonTrajectory", "A callable t -> (target, velocity), called back.")
        .def(nb::new_([](nb::object source, nb::object bridge, double start, double end) {
            return std::make_shared<PythonTrajectory>(std::move(source), std::move(bridge), start, end);
        }), "source"_a, "bridge"_a, "start"_a, "end"_a, "bridge(source, t) returns (placed, target, velocity).");
}

}  // namespace redik
