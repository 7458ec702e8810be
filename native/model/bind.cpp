// redik._native.model: the robot, one kinematics pass, and the SE(3) logarithm.
#include <nanobind/stl/optional.h>
#include <nanobind/stl/tuple.h>

#include "../core/bind.hpp"
#include "kinematics.hpp"
#include "lie.hpp"

namespace redik {

namespace {

void check_frame(const Robot& robot, Index frame) {
    require(0 <= frame && frame < robot.nframes(), "frame index out of range");
}

}  // namespace

void bind_model(nb::module_& m) {
    nb::class_<Robot>(m, "Robot", "A Pinocchio model handed over from Python (see redik.model.robot).")
        .def(nb::new_([](const std::string& serialized) { return std::make_shared<Robot>(serialized); }),
             "serialized"_a, "The robot of the text of pinocchio.Model.saveToString().")
        .def_prop_ro("nq", &Robot::nq)
        .def_prop_ro("nv", &Robot::nv)
        .def_prop_ro("njoints", &Robot::njoints)
        .def_prop_ro("nframes", &Robot::nframes)
        .def_prop_ro("mass", &Robot::mass, "The total mass, kg.")
        .def_prop_ro("lower", &Robot::lower, "(nq,) lower position limits, -inf where unbounded.")
        .def_prop_ro("upper", &Robot::upper, "(nq,) upper position limits, inf where unbounded.")
        .def_prop_ro("limit_index", &Robot::limit_index,
                     "(nv,) the q coordinate whose limits bound each tangent coordinate, or -1.")
        .def_prop_ro("periodic", &Robot::periodic, "(nq,) revolute coordinates whose range spans a full turn.")
        .def_prop_ro("velocity_limit", &Robot::velocity_limit, "(nv,) the URDF's joint speeds, inf where none.")
        .def_prop_ro("supports", &Robot::supports, "(njoints, nv) which tangent coordinates move each body.")
        .def("frame_joint", &Robot::frame_joint, "frame"_a, "The joint that moves a frame.")
        .def("integrate", [](const Robot& r, const ConstVectorRef& q, const ConstVectorRef& dq) {
            require(q.size() == r.nq() && dq.size() == r.nv(), "q (nq,) and dq (nv,)");
            Vector out(r.nq());
            r.integrate(q, dq, out);
            return out;
        }, "q"_a, "dq"_a, "q (+) dq (nq,).")
        .def("difference", [](const Robot& r, const ConstVectorRef& q0, const ConstVectorRef& q1) {
            require(q0.size() == r.nq() && q1.size() == r.nq(), "q0 and q1 (nq,)");
            Vector out(r.nv());
            r.difference(q0, q1, out);
            return out;
        }, "q0"_a, "q1"_a, "q1 (-) q0 (nv,).")
        .def("neutral", &Robot::neutral, "The neutral configuration (nq,).")
        .def("normalized", [](const Robot& r, const ConstVectorRef& q, double tol) {
            require(q.size() == r.nq(), "q must be (nq,)");
            return r.normalized(q, tol);
        }, "q"_a, "tol"_a, "Whether the (cos, sin) pairs and quaternions of q have unit norm, to tol.");

    nb::class_<Kinematics>(m, "Kinematics", "One thread's kinematics pass (see redik.model.kinematics).")
        .def(nb::init<std::shared_ptr<const Robot>>(), "robot"_a)
        .def("compute", [](Kinematics& k, const ConstVectorRef& q) {
            require(q.size() == k.robot().nq(), "q must be (nq,)");
            k.compute(q);
        }, "q"_a, "The pass at q: forward kinematics and joint Jacobians.")
        .def_prop_ro("q", &Kinematics::q)
        .def_prop_ro("stamp", &Kinematics::stamp, "Changes at every compute(), of any Kinematics.")
        .def("placement", [](Kinematics& k, Index frame) {
            check_frame(k.robot(), frame);
            return Matrix4(k.placement(frame).homogeneous());
        }, "frame"_a, "The frame's world placement, homogeneous (4, 4).")
        .def("joint_placement", [](const Kinematics& k, Index joint) {
            require(0 <= joint && joint < k.robot().njoints(), "joint index out of range");
            return Matrix4(k.joint_placement(joint).homogeneous());
        }, "joint"_a, "The world placement of a joint's body (4, 4).")
        .def("jacobian", [](Kinematics& k, Index frame, bool local) {
            check_frame(k.robot(), frame);
            return Matrix(k.jacobian(frame, local ? Reference::LOCAL : Reference::WORLD_ALIGNED));
        }, "frame"_a, "local"_a = false, "The frame Jacobian (6, nv): world-aligned, or the body twist's.")
        .def("joint_jacobians", [](const Kinematics& k) { return Matrix(k.joint_jacobians()); },
             "Every joint's Jacobian in the world frame, side by side (6, nv).")
        .def("jacobian_derivative", [](Kinematics& k, Index frame) {
            check_frame(k.robot(), frame);
            const Matrix& d = k.jacobian_derivative(frame);
            const size_t nv = static_cast<size_t>(k.robot().nv());
            // (6, nv nv) column-major is (nv, nv, 6) row-major: [k, i, a] = dJ[a, i]/dq_k.
            return numpy_copy(d.data(), {nv, nv, 6});
        }, "frame"_a, "dJ/dq of the world-aligned frame Jacobian, (nv, nv, 6): [k, i, :] = dJ[:, i]/dq_k.")
        .def("gravity", [](Kinematics& k) { return Vector(k.gravity()); }, "g(q) (nv,).")
        .def("gravity_jacobian", [](Kinematics& k) { return Matrix(k.gravity_jacobian()); }, "dg/dq (nv, nv).")
        .def("com", [](Kinematics& k) { return Vector3(k.com()); }, "The centre of mass (3,).")
        .def("com_jacobian", [](Kinematics& k) { return Matrix(k.com_jacobian()); }, "dcom/dq (3, nv).")
        .def("mass_matrix", [](Kinematics& k) { return Matrix(k.mass_matrix()); }, "M(q) (nv, nv).");

    m.def("log3", [](const Matrix3& rotation) { return log3(rotation); }, "rotation"_a,
          "The rotation vector w (3,) with rotation = exp3(w), |w| in [0, pi].");
    m.def("log6_and_jacobian", [](const Matrix4& placement) {
        Vector6 log;
        Matrix6 jacobian;
        log6_and_jacobian(rigid_placement(placement, "placement"), log, jacobian);
        return std::make_tuple(log, jacobian);
    }, "placement"_a, "log6 (6,) and Jlog6 (6, 6) of a homogeneous transform (4, 4).");
    m.def("rigid_inverse", [](const Matrix4& placement) -> std::optional<Matrix4> {
        Placement out;
        if (!rigid(placement, out)) return std::nullopt;
        return Matrix4(out.inverse().homogeneous());
    }, "placement"_a, "The inverse of a finite rigid transform (4, 4), or None if it is not one.");
    m.def("pose_error", [](const Matrix4& target_inverse, const Matrix4& placement, const ConstMatrixRef& world) {
        require(world.rows() == 6, "the world-aligned Jacobian must be (6, nv)");
        Vector residual(6);
        Matrix jacobian(6, world.cols());
        pose_error(rigid_placement(target_inverse, "target_inverse"), rigid_placement(placement, "placement"), world,
                   residual, jacobian);
        return std::make_tuple(residual, jacobian);
    }, "target_inverse"_a, "placement"_a, "jacobian_world"_a,
          "log6(T^-1 M) (6,) and Jlog6(T^-1 M) J_local (6, nv), from the world-aligned frame Jacobian.");
    m.def("pose_residual_rate", [](const Matrix4& target_inverse, const Matrix4& placement, const Vector6& velocity) {
        return pose_residual_rate(rigid_placement(target_inverse, "target_inverse"), rigid_placement(placement, "placement"),
                                  velocity);
    }, "target_inverse"_a, "placement"_a, "velocity"_a,
          "How fast log6(T^-1 M) changes (6,) when the target moves at (dp_T/dt, w_T) and M stays.");
}

}  // namespace redik
