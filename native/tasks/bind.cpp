// redik._native.tasks: the built-in tasks, compiled, and the bridge to tasks written in Python.
#include <nanobind/stl/tuple.h>

#include "../core/bind.hpp"
#include "../model/lie.hpp"
#include "clearance.hpp"
#include "dynamics.hpp"
#include "joints.hpp"
#include "point.hpp"
#include "pose.hpp"
#include "python.hpp"

namespace redik {

struct PythonTask::Callbacks {
    nb::object owner, bridge;
};

PythonTask::PythonTask(std::shared_ptr<const Robot> robot, Index dim, std::string name,
                       std::shared_ptr<Callbacks> callbacks)
    : Task(std::move(robot), dim, std::move(name)), callbacks_(std::move(callbacks)) {}

PythonTask::~PythonTask() {
    // The last reference to Python objects must be dropped with the GIL held.
    if (callbacks_.use_count() == 1 && Py_IsInitialized()) {
        nb::gil_scoped_acquire gil;
        callbacks_.reset();
    }
}

void PythonTask::write(Kinematics& kinematics, VectorRef residual, MatrixRef jacobian) const {
    nb::gil_scoped_acquire gil;
    const size_t dim = static_cast<size_t>(this->dim()), nv = static_cast<size_t>(robot().nv());
    std::vector<double> values(dim + dim * nv, 0.0);
    NumPy<double> r = numpy_view(values.data(), {dim});
    NumPy<double> j = numpy_view(values.data() + dim, {dim, nv});
    callbacks_->bridge.attr("write")(callbacks_->owner, nb::cast(&kinematics, nb::rv_policy::reference), r, j);
    residual = Eigen::Map<const Vector>(values.data(), this->dim());
    jacobian = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
        values.data() + dim, this->dim(), robot().nv());
}

Vector PythonTask::rate(Kinematics& kinematics, const ConstVectorRef& velocity) const {
    nb::gil_scoped_acquire gil;
    const nb::object out =
        callbacks_->bridge.attr("rate")(callbacks_->owner, nb::cast(&kinematics, nb::rv_policy::reference), Vector(velocity));
    Vector value = nb::cast<Vector>(out);
    require(value.size() == dim(), name() + ".residual_rate must return (dim,)");
    return value;
}

namespace {

void check_frame(const Robot& robot, Index frame) {
    require(0 <= frame && frame < robot.nframes(), "frame index out of range");
}

void write_into(const Task& task, Kinematics& kinematics, NumPy<double> residual, NumPy<double> jacobian) {
    const Index dim = task.dim(), nv = task.robot().nv();
    require(&kinematics.robot() == &task.robot(), "the kinematics belong to another robot than the task");
    require(residual.ndim() == 1 && static_cast<Index>(residual.shape(0)) == dim, "residual must be (dim,)");
    require(jacobian.ndim() == 2 && static_cast<Index>(jacobian.shape(0)) == dim &&
                static_cast<Index>(jacobian.shape(1)) == nv, "jacobian must be (dim, nv)");
    Vector r(dim);
    Matrix j(dim, nv);
    task.write(kinematics, r, j);
    auto rv = residual.view<double, nb::ndim<1>>();
    auto jv = jacobian.view<double, nb::ndim<2>>();
    for (Index i = 0; i < dim; ++i) {
        rv(i) = r[i];
        for (Index c = 0; c < nv; ++c) jv(i, c) = j(i, c);
    }
}

}  // namespace

void bind_tasks(nb::module_& m) {
    nb::class_<Task>(m, "Task", "A compiled task: r(q) and its Jacobian from one kinematics pass.")
        .def_prop_ro("dim", &Task::dim)
        .def_prop_ro("name", &Task::name)
        .def_prop_ro("compiled", &Task::compiled, "Whether it runs without the GIL (False: a Python task).")
        .def("write", &write_into, "kinematics"_a, "residual"_a, "jacobian"_a,
             "Write r(q) into residual (dim,) and dr/dq into jacobian (dim, nv), from kinematics at q.")
        .def("rate", &Task::rate, "kinematics"_a, "velocity"_a,
             "How fast r changes (dim,) when the target moves at velocity and q stays.")
        .def("clone", &Task::clone, "A copy with its own target.");

    nb::class_<PointTask, Task>(m, "PointTask", "r = p(q)[axes] - target for a frame's origin or the centre of mass.")
        .def(nb::new_([](std::shared_ptr<const Robot> robot, Index frame, std::vector<Index> axes, const Vector& target,
                         std::string name) {
            if (frame >= 0) check_frame(*robot, frame);
            return std::make_shared<PointTask>(robot, frame, std::move(axes), target, std::move(name));
        }), "robot"_a, "frame"_a, "axes"_a, "target"_a, "name"_a, "frame -1: the centre of mass.")
        .def_prop_rw("target", &PointTask::target, [](PointTask& t, const Vector& v) { t.set_target(v); });

    nb::class_<PoseTask, Task>(m, "PoseTask", "r = log6(T^-1 M(q)), M a frame's placement or frame b's in frame a.")
        .def(nb::new_([](std::shared_ptr<const Robot> robot, Index frame_b, Index frame_a, const Matrix4& target,
                         std::string name) {
            check_frame(*robot, frame_b);
            if (frame_a >= 0) check_frame(*robot, frame_a);
            return std::make_shared<PoseTask>(robot, frame_b, frame_a, rigid_placement(target, "target"), std::move(name));
        }), "robot"_a, "frame"_a, "frame_a"_a, "target"_a, "name"_a, "frame_a -1: placements in the world.")
        .def_prop_rw("target", [](const PoseTask& t) { return Matrix4(t.target().homogeneous()); },
                     [](PoseTask& t, const Matrix4& m) { t.set_target(rigid_placement(m, "target")); })
        .def("placement", [](const PoseTask& t, Kinematics& k) { return Matrix4(t.placement(k).homogeneous()); },
             "kinematics"_a, "The placement compared with the target (4, 4).");

    nb::class_<ContactTask, Task>(m, "ContactTask", "Several frames held at their placements, six rows each.")
        .def(nb::new_([](std::shared_ptr<const Robot> robot, const std::vector<Index>& frames,
                         const std::vector<Matrix4>& targets, std::string name) {
            require(frames.size() == targets.size() && !frames.empty(), "one target per frame, at least one frame");
            std::vector<PoseTask> poses;
            for (size_t k = 0; k < frames.size(); ++k) {
                check_frame(*robot, frames[k]);
                poses.emplace_back(robot, frames[k], -1, rigid_placement(targets[k], "target"), name);
            }
            return std::make_shared<ContactTask>(robot, std::move(poses), std::move(name));
        }), "robot"_a, "frames"_a, "targets"_a, "name"_a);

    nb::class_<StaticTorqueTask, Task>(m, "StaticTorqueTask", "s = J(q)^T w, the joint torques of a load at a frame.")
        .def(nb::new_([](std::shared_ptr<const Robot> robot, Index frame, const Vector6& wrench, std::string name) {
            check_frame(*robot, frame);
            return std::make_shared<StaticTorqueTask>(robot, frame, wrench, std::move(name));
        }), "robot"_a, "frame"_a, "wrench"_a, "name"_a)
        .def_prop_rw("wrench", &StaticTorqueTask::wrench, &StaticTorqueTask::set_wrench);

    nb::class_<GravityTorqueTask, Task>(m, "GravityTorqueTask", "s = g(q) on the actuated tangent coordinates.")
        .def(nb::new_([](std::shared_ptr<const Robot> robot, std::vector<Index> rows, std::string name) {
            for (const Index row : rows) require(0 <= row && row < robot->nv(), "rows must be tangent coordinates");
            return std::make_shared<GravityTorqueTask>(robot, std::move(rows), std::move(name));
        }), "robot"_a, "rows"_a, "name"_a);

    nb::class_<PostureTask, Task>(m, "PostureTask", "s = q (-) q_ref.")
        .def(nb::new_([](std::shared_ptr<const Robot> robot, const Vector& reference, std::string name) {
            return std::make_shared<PostureTask>(robot, reference, std::move(name));
        }), "robot"_a, "reference"_a, "name"_a)
        .def_prop_rw("reference", &PostureTask::reference,
                     [](PostureTask& t, const Vector& v) { t.set_reference(v); });

    nb::class_<JointCentringTask, Task>(m, "JointCentringTask", "s_i = (q_i - a_i) / range_i on the bounded joints.")
        .def(nb::new_([](std::shared_ptr<const Robot> robot, std::vector<Index> coordinates, std::vector<Index> tangent,
                         const Vector& middle, const Vector& inverse_range, std::string name) {
            for (size_t k = 0; k < coordinates.size(); ++k)
                require(0 <= coordinates[k] && coordinates[k] < robot->nq() && k < tangent.size() &&
                            0 <= tangent[k] && tangent[k] < robot->nv(), "coordinates within q, tangent within dq");
            return std::make_shared<JointCentringTask>(robot, std::move(coordinates), std::move(tangent), middle,
                                                       inverse_range, std::move(name));
        }), "robot"_a, "coordinates"_a, "tangent"_a, "middle"_a, "inverse_range"_a, "name"_a);

    nb::class_<ManipulabilityTask, Task>(m, "ManipulabilityTask", "s = 1 / (w + eps), w Yoshikawa's manipulability.")
        .def(nb::new_([](std::shared_ptr<const Robot> robot, Index frame, Index first, Index count, std::string name) {
            check_frame(*robot, frame);
            require(0 <= first && count > 0 && first + count <= 6, "rows [first, first + count) of the Jacobian");
            return std::make_shared<ManipulabilityTask>(robot, frame, first, count, std::move(name));
        }), "robot"_a, "frame"_a, "first"_a, "count"_a, "name"_a)
        .def("manipulability", &ManipulabilityTask::manipulability, "kinematics"_a)
        .def_prop_ro_static("EPSILON", [](nb::handle) { return ManipulabilityTask::EPSILON; });

    nb::class_<ClearanceTask, Task>(m, "ClearanceTask", "s = sum_k ((d_i - d_k) / d_i)^2 over the near pairs.")
        .def(nb::new_([](std::shared_ptr<const World> world, double influence, std::string name) {
            return std::make_shared<ClearanceTask>(world, influence, std::move(name));
        }), "world"_a, "influence"_a, "name"_a);

    nb::class_<PythonTask, Task>(m, "PythonTask", "A task written in Python, called back with the GIL.")
        .def(nb::new_([](std::shared_ptr<const Robot> robot, Index dim, std::string name, nb::object owner,
                         nb::object bridge) {
            auto callbacks = std::make_shared<PythonTask::Callbacks>();
            *callbacks = {std::move(owner), std::move(bridge)};
            return std::make_shared<PythonTask>(robot, dim, std::move(name), std::move(callbacks));
        }), "robot"_a, "dim"_a, "name"_a, "owner"_a, "bridge"_a,
             "bridge.write(owner, kinematics, residual, jacobian) fills the buffers; bridge.rate(owner, kinematics, "
             "velocity) returns dr/dt.");
}

}  // namespace redik
