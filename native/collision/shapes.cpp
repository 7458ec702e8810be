// coal's shapes, built from what Python describes of the robot's collision objects and the obstacles.
#include <coal/BVH/BVH_model.h>
#include <coal/shape/geometric_shapes.h>

#include "world.hpp"

namespace redik {

namespace {

void require_parameters(const Shape& shape, Index count) {
    require(shape.parameters.size() == count && shape.parameters.allFinite(),
            "a " + shape.kind + " takes " + std::to_string(count) + " finite parameters");
}

std::vector<coal::Vec3s> points_of(const Shape& shape) {
    require(shape.vertices.rows() > 0 && shape.vertices.allFinite(), "a " + shape.kind + " needs finite vertices");
    std::vector<coal::Vec3s> points;
    for (Index i = 0; i < shape.vertices.rows(); ++i) points.emplace_back(shape.vertices.row(i).transpose());
    return points;
}

}  // namespace

std::shared_ptr<coal::CollisionGeometry> make_shape(const Shape& shape) {
    std::shared_ptr<coal::ShapeBase> primitive;
    const Vector& p = shape.parameters;
    if (shape.kind == "sphere") {
        require_parameters(shape, 1);
        primitive = std::make_shared<coal::Sphere>(p[0]);
    } else if (shape.kind == "box") {
        require_parameters(shape, 3);
        primitive = std::make_shared<coal::Box>(p[0], p[1], p[2]);
    } else if (shape.kind == "capsule") {
        require_parameters(shape, 2);
        primitive = std::make_shared<coal::Capsule>(p[0], p[1]);
    } else if (shape.kind == "cylinder") {
        require_parameters(shape, 2);
        primitive = std::make_shared<coal::Cylinder>(p[0], p[1]);
    } else if (shape.kind == "cone") {
        require_parameters(shape, 2);
        primitive = std::make_shared<coal::Cone>(p[0], p[1]);
    } else if (shape.kind == "ellipsoid") {
        require_parameters(shape, 3);
        primitive = std::make_shared<coal::Ellipsoid>(p[0], p[1], p[2]);
    } else if (shape.kind == "halfspace") {
        require_parameters(shape, 4);
        primitive = std::make_shared<coal::Halfspace>(coal::Vec3s(p[0], p[1], p[2]), p[3]);
    } else if (shape.kind == "plane") {
        require_parameters(shape, 4);
        primitive = std::make_shared<coal::Plane>(coal::Vec3s(p[0], p[1], p[2]), p[3]);
    } else if (shape.kind == "convex") {
        // The hull of a hull's vertices is that hull; Python checked that they span a solid (meshes.py).
        auto points = std::make_shared<std::vector<coal::Vec3s>>(points_of(shape));
        const auto count = static_cast<unsigned int>(points->size());
        require(count >= 4, "a convex hull needs four vertices or more");
        primitive.reset(coal::ConvexBase::convexHull(points, count, false, "Qt"));
    } else if (shape.kind == "mesh") {
        require(shape.triangles.rows() > 0, "a mesh needs triangles");
        const std::vector<coal::Vec3s> points = points_of(shape);
        std::vector<coal::Triangle> triangles;
        for (Index t = 0; t < shape.triangles.rows(); ++t) {
            for (int k = 0; k < 3; ++k)
                require(0 <= shape.triangles(t, k) && shape.triangles(t, k) < shape.vertices.rows(),
                        "triangle corners must index the vertices");
            triangles.emplace_back(static_cast<coal::Triangle::index_type>(shape.triangles(t, 0)),
                                   static_cast<coal::Triangle::index_type>(shape.triangles(t, 1)),
                                   static_cast<coal::Triangle::index_type>(shape.triangles(t, 2)));
        }
        auto mesh = std::make_shared<coal::BVHModel<coal::OBBRSS>>();
        mesh->beginModel();
        mesh->addSubModel(points, triangles);
        mesh->endModel();
        mesh->computeLocalAABB();
        return mesh;
    } else {
        throw InvalidInput("coal shapes of kind '" + shape.kind + "' are not supported by redik's collision pairs");
    }
    primitive->setSweptSphereRadius(shape.swept);
    primitive->computeLocalAABB();
    return primitive;
}

}  // namespace redik
