// redik._native: the compiled core of redik, one submodule per room.
//
// This file only assembles the rooms, and turns the core's errors into redik's.
#include <Python.h>

#include <coal/config.hh>
#include <pinocchio/config.hpp>

#include "collision/world.hpp"
#include "core/bind.hpp"

namespace {

// redik.errors, imported when a first error is raised: the core is imported by redik itself.
void raise_as(const char* name, const char* message) {
    nanobind::object type = nanobind::module_::import_("redik.errors").attr(name);
    PyErr_SetString(type.ptr(), message);
}

}  // namespace

NB_MODULE(_native, m) {
    namespace nb = nanobind;
    m.doc() = "The compiled core of redik: each submodule is a room of the package (see its Python home).";
    nb::register_exception_translator([](const std::exception_ptr& error, void*) {
        try {
            std::rethrow_exception(error);
        } catch (const redik::CollisionError& e) {
            nanobind::object type = nanobind::module_::import_("redik.errors").attr("CollisionError");
            nanobind::object error = type(e.what(), nanobind::make_tuple(e.pair.first, e.pair.second), e.distance);
            PyErr_SetObject(type.ptr(), error.ptr());
        } catch (const redik::InvalidInput& e) {
            raise_as("InvalidInput", e.what());
        } catch (const redik::NumericalError& e) {
            raise_as("NumericalError", e.what());
        }
    });
    m.attr("PINOCCHIO_VERSION") = PINOCCHIO_VERSION;
#if defined(__clang__)
    m.attr("COMPILER") = "clang " __clang_version__;
#elif defined(__GNUC__)
    m.attr("COMPILER") = "gcc " __VERSION__;
#else
    m.attr("COMPILER") = "unknown";
#endif
    m.attr("COAL_VERSION") = COAL_VERSION;
    m.attr("EIGEN_VERSION") = std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) + "." +
                              std::to_string(EIGEN_MINOR_VERSION);
    nb::module_ model = m.def_submodule("model", "The robot, its kinematics and the SE(3) logarithm (redik.model).");
    redik::bind_model(model);
    nb::module_ resolve = m.def_submodule("resolve", "Redundancy resolution: matrices in, increments out (redik.resolve).");
    redik::bind_resolve(resolve);
    nb::module_ collision = m.def_submodule("collision", "The pairs of bodies that coal measures (redik.model.collision).");
    redik::bind_collision(collision);
    nb::module_ tasks = m.def_submodule("tasks", "The built-in tasks, compiled (redik.tasks).");
    redik::bind_tasks(tasks);
    nb::module_ limits = m.def_submodule("limits", "The built-in limits, compiled (redik.limits).");
    redik::bind_limits(limits);
    nb::module_ trajectory = m.def_submodule("trajectory", "Trajectories that a controller tracks (redik.trajectory).");
    redik::bind_trajectory(trajectory);
    nb::module_ solvers = m.def_submodule("solvers", "Stacks, runs and batches (redik.solvers).");
    redik::bind_solvers(solvers);
    redik::bind_ik(solvers);
    redik::bind_track(solvers);
}
