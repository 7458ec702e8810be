// The kinematics of one frame, for the IK loop: a compiled chain of one-degree-of-freedom joints,
// or any Pinocchio model through Python. The documented home is redik/solvers/reach.py.
#pragma once

#include <cmath>
#include <vector>

#include "matrix.hpp"

namespace redik {

// What the IK loop needs of a robot: where the frame is and how it moves, and how q moves.
class FrameKinematics {
  public:
    FrameKinematics(Index nq, Index nv, Vector neutral) : nq(nq), nv(nv), neutral(std::move(neutral)) {}
    virtual ~FrameKinematics() = default;
    // The frame's world placement (4, 4) and its world-aligned Jacobian (6, nv), both row-major.
    virtual void frame(const double* q, double* placement, double* jacobian) = 0;
    // out = q (+) dq, on the joints' manifolds.
    virtual void integrate(const double* q, const double* dq, double* out) = 0;
    // Whether frame and integrate may run on several threads at once (no Python inside).
    virtual bool threadsafe() const = 0;

    const Index nq, nv;
    const Vector neutral;
};

enum JointKind : int { REVOLUTE = 0, PRISMATIC = 1, REVOLUTE_UNBOUNDED = 2 };

// A rigid transform: rotation (row-major) and translation.
struct Rigid {
    double r[3][3];
    double p[3];
};

inline Rigid compose(const Rigid& a, const Rigid& b) {
    Rigid out;
    for (int i = 0; i < 3; ++i) {
        for (int j = 0; j < 3; ++j) out.r[i][j] = a.r[i][0] * b.r[0][j] + a.r[i][1] * b.r[1][j] + a.r[i][2] * b.r[2][j];
        out.p[i] = a.r[i][0] * b.p[0] + a.r[i][1] * b.p[1] + a.r[i][2] * b.p[2] + a.p[i];
    }
    return out;
}

// A joint of the chain: its kind, unit axis (in its own frame), coordinates, and where it sits in its parent.
struct ChainJoint {
    int kind;
    double axis[3];
    Index q, v;
    Rigid placement;
};

// Revolute (q = angle, or (cos, sin) when unbounded) and prismatic joints, aligned or not: the joints of
// serial arms. frame() walks only the support of the frame, the joints between it and the world.
class Chain final : public FrameKinematics {
  public:
    Chain(std::vector<ChainJoint> joints, std::vector<Index> support, Rigid frame, Index nq, Index nv, Vector neutral)
        : FrameKinematics(nq, nv, std::move(neutral)),
          joints_(std::move(joints)),
          support_(std::move(support)),
          frame_(frame) {}

    void frame(const double* q, double* placement, double* jacobian) override {
        for (Index k = 0; k < 6 * nv; ++k) jacobian[k] = 0.0;
        Rigid current = {{{1.0, 0.0, 0.0}, {0.0, 1.0, 0.0}, {0.0, 0.0, 1.0}}, {0.0, 0.0, 0.0}};
        for (const Index index : support_) {
            const ChainJoint& joint = joints_[index];
            current = compose(current, joint.placement);
            double axis[3];
            for (int i = 0; i < 3; ++i)
                axis[i] = current.r[i][0] * joint.axis[0] + current.r[i][1] * joint.axis[1] +
                          current.r[i][2] * joint.axis[2];
            const Index v = joint.v;
            if (joint.kind == PRISMATIC) {
                const double d = q[joint.q];
                for (int i = 0; i < 3; ++i) {
                    current.p[i] += d * axis[i];
                    jacobian[i * nv + v] = axis[i];
                }
                continue;
            }
            // Revolute: the angular rows hold the axis; the linear rows the joint's origin until the
            // frame's origin is known, below.
            for (int i = 0; i < 3; ++i) {
                jacobian[(3 + i) * nv + v] = axis[i];
                jacobian[i * nv + v] = current.p[i];
            }
            const double c = joint.kind == REVOLUTE ? std::cos(q[joint.q]) : q[joint.q];
            const double s = joint.kind == REVOLUTE ? std::sin(q[joint.q]) : q[joint.q + 1];
            rotate(current, joint.axis, c, s);
        }
        current = compose(current, frame_);
        for (const Index index : support_) {
            const ChainJoint& joint = joints_[index];
            if (joint.kind == PRISMATIC) continue;
            const Index v = joint.v;
            const double a[3] = {jacobian[3 * nv + v], jacobian[4 * nv + v], jacobian[5 * nv + v]};
            const double d[3] = {current.p[0] - jacobian[v], current.p[1] - jacobian[nv + v],
                                 current.p[2] - jacobian[2 * nv + v]};
            jacobian[v] = a[1] * d[2] - a[2] * d[1];
            jacobian[nv + v] = a[2] * d[0] - a[0] * d[2];
            jacobian[2 * nv + v] = a[0] * d[1] - a[1] * d[0];
        }
        for (int i = 0; i < 3; ++i) {
            for (int j = 0; j < 3; ++j) placement[4 * i + j] = current.r[i][j];
            placement[4 * i + 3] = current.p[i];
            placement[12 + i] = 0.0;
        }
        placement[15] = 1.0;
    }

    void integrate(const double* q, const double* dq, double* out) override {
        for (Index i = 0; i < nq; ++i) out[i] = q[i];
        for (const ChainJoint& joint : joints_) {
            const double step = dq[joint.v];
            if (joint.kind != REVOLUTE_UNBOUNDED) {
                out[joint.q] = q[joint.q] + step;
                continue;
            }
            // (cos, sin) turned by the step, then brought back to the unit circle to first order, as
            // Pinocchio does: the rounding of each step would otherwise accumulate.
            const double c = q[joint.q], s = q[joint.q + 1];
            const double cs = std::cos(step), sn = std::sin(step);
            const double x = c * cs - s * sn, y = s * cs + c * sn;
            const double scale = 0.5 * (3.0 - (x * x + y * y));
            out[joint.q] = scale * x;
            out[joint.q + 1] = scale * y;
        }
    }

    bool threadsafe() const override { return true; }

  private:
    // current.r <- current.r exp(theta [axis]), given cos theta and sin theta (Rodrigues).
    static void rotate(Rigid& current, const double* a, double c, double s) {
        const double t = 1.0 - c;
        const double m[3][3] = {{c + t * a[0] * a[0], t * a[0] * a[1] - s * a[2], t * a[0] * a[2] + s * a[1]},
                                {t * a[1] * a[0] + s * a[2], c + t * a[1] * a[1], t * a[1] * a[2] - s * a[0]},
                                {t * a[2] * a[0] - s * a[1], t * a[2] * a[1] + s * a[0], c + t * a[2] * a[2]}};
        for (int i = 0; i < 3; ++i) {
            const double row[3] = {current.r[i][0], current.r[i][1], current.r[i][2]};
            for (int j = 0; j < 3; ++j) current.r[i][j] = row[0] * m[0][j] + row[1] * m[1][j] + row[2] * m[2][j];
        }
    }

    std::vector<ChainJoint> joints_;
    std::vector<Index> support_;
    Rigid frame_;
};

}  // namespace redik
