// redik._native.collision: the bodies and pairs that coal measures, and their distances with gradients.
#include <nanobind/stl/pair.h>
#include <nanobind/stl/tuple.h>

#include <limits>

#include "../core/bind.hpp"
#include "../model/lie.hpp"
#include "world.hpp"

namespace redik {

namespace {

Vector measured(const World& world, PairState& state, Kinematics& kinematics) {
    world.place(state, kinematics);
    world.run(state);
    Vector out(static_cast<Index>(state.selected.size()));
    for (size_t k = 0; k < state.selected.size(); ++k) out[static_cast<Index>(k)] = state.results(0, state.selected[k]);
    return out;
}

}  // namespace

void bind_collision(nb::module_& m) {
    m.attr("TOLERANCE") = World::TOLERANCE;
    m.attr("EPA_TOLERANCE") = World::EPA_TOLERANCE;
    m.def("coal_work", [] {
        const CoalWork work = coal_work();
        return std::make_tuple(work.pairs, work.seconds);
    }, "(pairs measured, seconds spent in coal) by every coal pass of this process since the last reset.");
    m.def("reset_coal_work", &reset_coal_work, "Start counting coal's work afresh.");
    m.attr("SLACK") = World::SLACK;

    nb::class_<Pose>(m, "Pose", "An obstacle's pose in the world, which the pairs read at every evaluation.")
        .def(nb::new_([](const Matrix4& m) { return std::make_shared<Pose>(rigid_placement(m, "pose")); }), "pose"_a)
        .def("get", [](const Pose& p) { return Matrix4(p.get().homogeneous()); })
        .def("set", [](Pose& p, const Matrix4& m) { p.set(rigid_placement(m, "pose")); }, "pose"_a);

    nb::class_<Shape>(m, "Shape", "A coal shape as redik describes it (see redik.model.collision.distances).")
        .def(nb::init<>())
        .def_rw("kind", &Shape::kind)
        .def_rw("parameters", &Shape::parameters)
        .def_rw("vertices", &Shape::vertices)
        .def_rw("triangles", &Shape::triangles)
        .def_rw("swept", &Shape::swept);

    nb::class_<Body>(m, "Body", "A body of a pair: its shape, what moves it, and its bounding capsule.")
        .def(nb::new_([](const Shape& shape, Index joint, const Matrix4& placement, std::shared_ptr<Pose> pose) {
            Body body;
            body.shape = make_shape(shape);
            body.joint = joint;
            body.placement = rigid_placement(placement, "placement");
            body.pose = std::move(pose);
            return body;
        }), "shape"_a, "joint"_a, "placement"_a, "pose"_a = nb::none(),
             "A robot's body (joint >= 1, placement in the joint's frame) or an obstacle (joint 0 and its pose).")
        .def("bound", [](Body& b, const Vector3& start, const Vector3& end, double radius, const Vector3& box) {
            b.segment_start = start;
            b.segment_end = end;
            b.radius = radius;
            b.box = box;
        }, "start"_a, "end"_a, "radius"_a, "box"_a,
             "Its bounding capsule [start, end] of radius in its own frame, and a box's half sides (else zeros).");

    nb::class_<PairState>(m, "State", "What one caller measures in: placements, distances, coal's results.");

    nb::class_<World>(m, "World", "The bodies and pairs that redik keeps apart; immutable, shared by threads.")
        .def(nb::new_([](std::shared_ptr<const Robot> robot, std::vector<Body> bodies,
                         std::vector<std::pair<Index, Index>> pairs,
                         std::vector<std::pair<std::string, std::string>> names, const Matrix& motion) {
            return std::make_shared<World>(robot, std::move(bodies), std::move(pairs), std::move(names), motion);
        }), "robot"_a, "bodies"_a, "pairs"_a, "names"_a, "motion"_a)
        .def_prop_ro("pairs", &World::pairs)
        .def("state", [](const World& w) { return w.state().release(); }, nb::rv_policy::take_ownership,
             "A measurement state for one caller.")
        .def("distances", [](const World& w, PairState& state, Kinematics& kinematics, const std::vector<Index>& pairs) {
            if (pairs.empty()) w.select_all(state); else w.select(state, pairs);
            nb::gil_scoped_release release;
            return measured(w, state, kinematics);
        }, "state"_a, "kinematics"_a, "pairs"_a = std::vector<Index>(),
             "The signed distances of the listed pairs (all by default) at the pass's configuration, m.")
        .def("near", [](const World& w, PairState& state, Kinematics& kinematics, double within) {
            std::vector<Index> pairs;
            std::vector<double> distances;
            Witnesses nearest;
            {
                nb::gil_scoped_release release;
                w.place(state, kinematics);
                if (within == std::numeric_limits<double>::infinity())
                    w.select_all(state);
                else
                    w.cull(state, std::max(within, 0.0), std::numeric_limits<double>::quiet_NaN());
                w.run(state);
                w.read(state, within, pairs, distances);
                w.witness(state, kinematics.joint_jacobians(), pairs, nearest);
            }
            return std::make_tuple(pairs, distances, nearest.point1, nearest.point2, nearest.normal, nearest.gradient);
        }, "state"_a, "kinematics"_a, "within"_a,
             "The pairs closer than within (m) at the pass's configuration: their indices, distances, witness "
             "points (r, 3) on each body, normals (r, 3) and gradients dd/dq (r, nv). Pairs whose capsule bound is "
             "beyond within are not measured.")
        .def("check", [](const World& w, double margin, const Vector& distances) {
            require(distances.size() == w.pairs(), "distances must be (pairs,)");
            w.check(margin, distances);
        }, "margin"_a, "distances"_a, "Raise CollisionError for the closest pair below margin, if any.")
        .def("lower_bounds", [](const World& w, PairState& state, Kinematics& kinematics) {
            w.place(state, kinematics);
            w.cull(state, 0.0, std::numeric_limits<double>::quiet_NaN());
            return Vector(state.lower);
        }, "state"_a, "kinematics"_a, "Each pair's capsule bound on its distance at the pass's configuration.");
}

}  // namespace redik
