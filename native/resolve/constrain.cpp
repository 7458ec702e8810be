#include "constrain.hpp"

#include <Eigen/Cholesky>

#include <cmath>

namespace redik {

namespace {

// A row counts as violated when it misses its bound by more than this, relative to the terms of G_i dq - h_i.
constexpr double ROW_TOLERANCE = 1e-12;

// Take joint c out of every level and row, its motion `value` moved into the wanted increments; decouple it
// in A (its row and column of I).
void fix_joint(Levels& levels, Rows* rows, Index c, double value, bool weighted) {
    levels.wanted -= levels.jacobians.col(c) * value;
    levels.jacobians.col(c).setZero();
    if (rows != nullptr) {
        rows->bounds -= rows->matrix.col(c) * value;
        rows->matrix.col(c).setZero();
    }
    if (weighted) {
        levels.weighting.row(c).setZero();
        levels.weighting.col(c).setZero();
        levels.weighting(c, c) = 1.0;
    }
}

// Put the saturated joints' fixed motion back, in the primary's increment, and leave them out of the nullities.
void keep_fixed(LevelSteps& out, const Mask& saturated, const Vector& fixed) {
    const int count = static_cast<int>(saturated.count());
    if (count == 0) return;
    for (Index i = 0; i < saturated.size(); ++i) {
        if (!saturated[i]) continue;
        // Minimum-norm solutions leave only rounding on the zeroed columns.
        out.increments.col(i).setZero();
        out.increments(0, i) = fixed[i];
    }
    out.nullities.array() -= count;
}

Vector total_of(const LevelSteps& steps) { return steps.increments.colwise().sum().transpose(); }

// The inactive row that total violates the most, by its distance to the half-space in joint space; -1 if none.
Index most_violated(const Rows& rows, const Vector& total, const Mask& active) {
    Index out = -1;
    double worst = 0.0;
    for (Index row = 0; row < rows.count(); ++row) {
        if (active[row]) continue;
        const auto g = rows.matrix.row(row);
        const double change = g.dot(total), norm2 = g.squaredNorm();
        const double scale = std::fabs(rows.bounds[row]) + (g.transpose().cwiseProduct(total)).cwiseAbs().sum();
        const double excess = rows.bounds[row] - change;
        // A row without a free column cannot be met by any step: nothing to activate.
        if (norm2 == 0.0 || !(excess > ROW_TOLERANCE * scale)) continue;
        const double distance = excess / std::sqrt(norm2);
        if (distance > worst) {
            worst = distance;
            out = row;
        }
    }
    return out;
}

bool violates(const Rows& rows, Index row, const Vector& x) {
    const auto g = rows.matrix.row(row);
    const double scale = std::fabs(rows.bounds[row]) + (g.transpose().cwiseProduct(x)).cwiseAbs().sum();
    return rows.bounds[row] - g.dot(x) > ROW_TOLERANCE * scale;
}

// The stack resolved under the equalities G_a dq = h_a of the active rows: dq_C = G_aA^+ h_a, every level
// in the null space of G_a (the primary through primary_within), dq_C counted in the primary's increment.
LevelSteps resolve_under(const Resolution& s, const Levels& levels, const Rows& rows, const Mask& active) {
    const Index engaged = active.count(), n = rows.matrix.cols();
    Matrix equalities(engaged, n);
    Vector values(engaged);
    for (Index row = 0, next = 0; row < rows.count(); ++row) {
        if (!active[row]) continue;
        equalities.row(next) = rows.matrix.row(row);
        values[next++] = rows.bounds[row];
    }
    // Hard constraints: met exactly where they can be, so never damped.
    const LeastSquares above = weighted_pseudoinverse(equalities, values, levels.weighting, s.weighted(), 0.0,
                                                      s.rtol * equalities.norm());
    return resolve_levels(s, levels, &above);
}

// Where the box and the rows conflict, the largest s in [0, 1] with start + s (total - start) meeting every
// row that start meets; 1 if none is violated.
double row_fraction(const Rows& rows, const Vector& start, const Vector& total) {
    double fraction = 1.0;
    const Vector along = total - start;
    for (Index row = 0; row < rows.count(); ++row) {
        if (!violates(rows, row, total) || violates(rows, row, start)) continue;
        const double slack = rows.matrix.row(row).dot(start) - rows.bounds[row];  // >= 0 at start
        const double change = rows.matrix.row(row).dot(along);                    // < 0: it falls to a violation
        if (change < 0.0) fraction = std::min(fraction, slack / -change);
    }
    return fraction;
}

}  // namespace

Critical most_critical(const ConstVectorRef& total, const Mask& saturated, const Box& box) {
    Critical out;
    double worst = 0.0;
    for (Index i = 0; i < total.size(); ++i) {
        if (saturated[i]) continue;
        const double value = total[i];
        double excess, limit;
        if (value > box.upper[i]) {
            excess = value - box.upper[i];
            limit = box.upper[i];
        } else if (value < box.lower[i]) {
            excess = box.lower[i] - value;
            limit = box.lower[i];
        } else {
            continue;
        }
        const double relative = excess / std::max(std::fabs(value), excess);
        if (relative > worst) {
            out.index = i;
            worst = relative;
            out.bound = limit;
        }
    }
    return out;
}

LevelSteps saturate(const Resolution& s, Levels levels, const Box& box, Mask& saturated) {
    const Index n = levels.jacobians.cols();
    saturated.setConstant(n, false);
    Vector fixed = Vector::Zero(n);
    LevelSteps out;
    for (Index count = 0;; ++count) {
        out = resolve_levels(s, levels);
        if (!out.finite || count == n) break;
        const Critical critical = most_critical(total_of(out), saturated, box);
        if (critical.index < 0) break;
        fix_joint(levels, nullptr, critical.index, critical.bound, s.weighted());
        fixed[critical.index] = critical.bound;
        saturated[critical.index] = true;
    }
    keep_fixed(out, saturated, fixed);
    return out;
}

LevelSteps constrain(const Resolution& s, Levels levels, const Box* box, const Rows& rows_in, Held& held) {
    const Index n = levels.jacobians.cols(), r = rows_in.count();
    Mask& saturated = held.saturated;
    Mask& active = held.active;
    Conflict& conflict = held.conflict;
    Rows rows = rows_in;
    Vector fixed = Vector::Zero(n);
    saturated.setConstant(n, false);
    active.setConstant(r, false);
    Index count = 0;
    LevelSteps out;
    for (Index round = 0;; ++round) {
        out = active.any() ? resolve_under(s, levels, rows, active) : resolve_levels(s, levels);
        if (!out.finite || round == n + r) break;
        const Vector total = total_of(out);
        if (box != nullptr && count < n) {
            const Critical critical = most_critical(total, saturated, *box);
            if (critical.index >= 0) {
                fix_joint(levels, &rows, critical.index, critical.bound, s.weighted());
                fixed[critical.index] = critical.bound;
                saturated[critical.index] = true;
                ++count;
                continue;
            }
        }
        const Index row = most_violated(rows, total, active);
        if (row < 0) break;
        active[row] = true;
    }
    keep_fixed(out, saturated, fixed);
    conflict = Conflict();
    if (!out.finite || r == 0) return out;
    const Vector total = total_of(out);
    bool violated = false;
    for (Index row = 0; row < r && !violated; ++row) violated = violates(rows_in, row, total);
    if (!violated) return out;
    // The box left a violated row no free joint. Shorten the step towards the point of the box nearest to
    // no motion, which keeps it within the box; where that point violates a row too, towards no motion,
    // which meets every row with h <= 0: the rows come first.
    conflict.found = true;
    Vector start = Vector::Zero(n);
    if (box != nullptr) start = Vector::Zero(n).cwiseMax(box->lower).cwiseMin(box->upper);
    for (Index row = 0; row < r && conflict.box_kept; ++row) conflict.box_kept = !violates(rows_in, row, start);
    if (!conflict.box_kept) start.setZero();
    conflict.scale = row_fraction(rows_in, start, total);
    const double keep = conflict.scale;
    // Each level keeps its share of the shortened step; the start's motion goes to the primary.
    out.increments *= keep;
    out.increments.row(0) += (1.0 - keep) * start.transpose();
    return out;
}

DampedStep::DampedStep(Index n) : n_(n), saturated_(n), free_(static_cast<size_t>(n)) {}

void DampedStep::operator()(const ConstMatrixRef& jacobian, const ConstVectorRef& residual, double damping,
                            const Box& box, VectorRef dq) {
    dq.setZero();
    saturated_.setConstant(false);
    const double trace = jacobian.squaredNorm();  // trace(J^T J)
    if (trace == 0.0) return;  // J = 0: no joint moves the task
    const double shift = std::max(damping * damping, 1e-12 * trace);
    if (jacobian.rows() == 6)
        saturate<6>(jacobian, residual, shift, box, dq);
    else if (jacobian.rows() == 3)
        saturate<3>(jacobian, residual, shift, box, dq);
    else
        saturate<Eigen::Dynamic>(jacobian, residual, shift, box, dq);
}

// Each round solves the damped normal equations of the free joints f, with e = r + J_s dq_s the residual with
// the saturated joints' motion, by the smaller of their two forms:
//     dq_f = -J_f^T (J_f J_f^T + shift I)^{-1} e        (m, m), while at least m joints are free;
//     dq_f = -(J_f^T J_f + shift I)^{-1} J_f^T e        (f, f), once fewer are.
// The (m, m) system starts from every joint, and each joint that saturates leaves it as a rank-one term. Every
// matrix has at most M rows and columns, fixed at compile time (no allocation) when M is m.
template <int M>
void DampedStep::saturate(const ConstMatrixRef& jacobian, const ConstVectorRef& residual, double shift,
                          const Box& box, VectorRef dq) {
    using Square = Eigen::Matrix<double, M, M>;
    using Column = Eigen::Matrix<double, M, 1>;
    using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, M, M>;
    using SmallColumn = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, M, 1>;
    const Index n = n_, m = jacobian.rows();
    // Column i of J, of fixed size when M is.
    const auto column = [&](Index i) { return Eigen::Map<const Column>(jacobian.col(i).data(), m); };
    Square system = shift * Square::Identity(m, m);
    for (Index i = 0; i < n; ++i) system.noalias() += column(i) * column(i).transpose();
    Column error = residual;
    for (Index round = 0, count = n; round < n + 1; ++round, --count) {
        if (count >= m) {
            const Column y = Eigen::LLT<Square>(system).solve(error);
            for (Index i = 0; i < n; ++i)
                if (!saturated_[i]) dq[i] = -column(i).dot(y);
        } else {
            Index p = 0;
            for (Index i = 0; i < n; ++i)
                if (!saturated_[i]) free_[static_cast<size_t>(p++)] = i;
            Small normal(count, count);  // its lower triangle, which the LLT reads
            SmallColumn rhs(count);
            for (p = 0; p < count; ++p) {
                const auto a = column(free_[static_cast<size_t>(p)]);
                rhs[p] = -a.dot(error);
                for (Index c = 0; c <= p; ++c) normal(p, c) = a.dot(column(free_[static_cast<size_t>(c)]));
                normal(p, p) += shift;
            }
            Eigen::LLT<Small>(normal).solveInPlace(rhs);
            for (p = 0; p < count; ++p) dq[free_[static_cast<size_t>(p)]] = rhs[p];
        }
        const Critical critical = most_critical(dq, saturated_, box);
        if (critical.index < 0) return;
        saturated_[critical.index] = true;
        dq[critical.index] = critical.bound;
        const auto fixed = column(critical.index);
        system.noalias() -= fixed * fixed.transpose();
        error.noalias() += critical.bound * fixed;
    }
}

}  // namespace redik
