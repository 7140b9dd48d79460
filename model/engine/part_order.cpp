// Sorting a shape's parts into the order the network was trained with, and back.
#include "model/engine/part_order.h"

#include <algorithm>
#include <numeric>
#include <tuple>

#include "io/error.h"

namespace partasm::model {

std::vector<std::size_t> size_part_order(const io::ShapeRecord& r, int points) {
    const std::size_t P = r.part_count();
    std::vector<std::tuple<double, double>> key(P);
    for (std::size_t i = 0; i < P; ++i) {
        const io::PointMatrix& c = r.points[i];
        const Eigen::Index n = points > 0 ? std::min<Eigen::Index>(points, c.rows()) : c.rows();
        if (n == 0) continue;
        const Eigen::RowVector3f e =
            c.topRows(n).colwise().maxCoeff() - c.topRows(n).colwise().minCoeff();
        key[i] = {double(e.sum()), double(e.maxCoeff())};
    }
    std::vector<std::size_t> order(P);
    std::iota(order.begin(), order.end(), std::size_t(0));
    const bool has_eq = r.equivalence.size() == P;
    std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
        if (std::get<0>(key[a]) != std::get<0>(key[b]))
            return std::get<0>(key[a]) > std::get<0>(key[b]);
        if (std::get<1>(key[a]) != std::get<1>(key[b]))
            return std::get<1>(key[a]) > std::get<1>(key[b]);
        if (has_eq && r.equivalence[a] != r.equivalence[b])
            return r.equivalence[a] < r.equivalence[b];
        return a < b;
    });
    return order;
}

void check_part_order(const std::string& part_order) {
    if (part_order != "dataset" && part_order != "size")
        throw Error(ErrorKind::usage, "part_order '" + part_order + "': expected dataset or size");
}

NetworkOrder::NetworkOrder(const std::vector<const io::ShapeRecord*>& shapes,
                           const std::string& part_order, int points) {
    check_part_order(part_order);
    if (part_order == "dataset") {
        ptrs_ = shapes;
        return;
    }
    copies_.reserve(shapes.size());
    for (const io::ShapeRecord* r : shapes) {
        orders_.push_back(size_part_order(*r, points));
        copies_.push_back(io::permute_parts(*r, orders_.back()));
    }
    for (const io::ShapeRecord& r : copies_) ptrs_.push_back(&r);
}

void NetworkOrder::restore(std::size_t i, io::PoseMatrix& poses) const {
    if (orders_.empty()) return;
    const std::vector<std::size_t>& order = orders_.at(i);
    io::PoseMatrix back(poses.rows(), poses.cols());
    for (std::size_t k = 0; k < order.size(); ++k)
        back.row(Eigen::Index(order[k])) = poses.row(Eigen::Index(k));
    poses = back;
}

std::vector<bool> NetworkOrder::to_network(std::size_t i, const std::vector<bool>& mask) const {
    if (orders_.empty()) return mask;
    const std::vector<std::size_t>& order = orders_.at(i);
    if (mask.size() != order.size()) return mask;  // check_placed_masks (prediction.h) refuses it
    std::vector<bool> out(order.size());
    for (std::size_t k = 0; k < order.size(); ++k) out[k] = mask[order[k]];
    return out;
}

}  // namespace partasm::model
