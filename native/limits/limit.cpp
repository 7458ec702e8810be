#include "limit.hpp"

#include <algorithm>

namespace redik {

void RowsBuilder::append(const Matrix& matrix, const Vector& bounds,
                         std::vector<std::pair<std::string, std::string>> labels) {
    const Index before = rows.matrix.rows(), count = matrix.rows();
    rows.matrix.conservativeResize(before + count, matrix.cols());
    rows.matrix.bottomRows(count) = matrix;
    rows.bounds.conservativeResize(before + count);
    rows.bounds.tail(count) = bounds;
    for (auto& label : labels) names.push_back(std::move(label));
}

void Limit::bound(Kinematics&, const Vector&, Box&, Report&) const {}
void Limit::rows(Kinematics&, RowsBuilder&, LimitState*) const {}
double Limit::admit(Kinematics&, const Vector&, const Landing&, LimitState*) const { return 1.0; }
void Limit::project(const Vector&, VectorRef) const {}
void Limit::check_start(Kinematics&, LimitState*) const {}
bool Limit::clear(Kinematics&, LimitState*) const { return true; }

bool narrow(Box& box, Index v, double low, double high) {
    const double lower = box.lower[v], upper = box.upper[v];
    box.lower[v] = std::max(lower, std::min(low, upper));
    box.upper[v] = std::min(upper, std::max(high, lower));
    return low <= upper && high >= lower;
}

}  // namespace redik
