// Comparing two scenes or two assembly reports part by part, within a tolerance.
#include "pipeline/report/scene_diff.h"

#include <fmt/format.h>

#include <algorithm>
#include <cstring>
#include <map>
#include <nlohmann/json.hpp>

namespace partasm::pipeline {

namespace {

constexpr std::uint64_t kFnvOffset = 0xcbf29ce484222325ull;
constexpr std::uint64_t kFnvPrime = 0x100000001b3ull;

void fnv(std::uint64_t& h, const void* data, std::size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < bytes; ++i) {
        h ^= p[i];
        h *= kFnvPrime;
    }
}

void fnv_u64(std::uint64_t& h, std::uint64_t v) {
    unsigned char b[8];
    for (int i = 0; i < 8; ++i) b[i] = static_cast<unsigned char>(v >> (8 * i));  // little-endian
    fnv(h, b, 8);
}

std::string hex(std::uint64_t v) { return fmt::format("{:016x}", v); }

double vertex_distance(const io::Part& a, const io::Part& b) {
    const Eigen::MatrixX3d wa = io::world_positions(a), wb = io::world_positions(b);
    if (wa.rows() == 0) return 0.0;
    return (wa - wb).rowwise().norm().maxCoeff();
}

bool same_topology(const io::Mesh& a, const io::Mesh& b) {
    return a.positions.rows() == b.positions.rows() && a.triangles.rows() == b.triangles.rows() &&
           a.triangles == b.triangles;
}

// Shared bookkeeping of both comparisons: names on each side and their order.
std::vector<std::pair<int, int>> match_names(const std::vector<std::string>& a,
                                             const std::vector<std::string>& b, SceneDiff& d) {
    std::vector<std::pair<int, int>> common;
    std::map<std::string, int> index_a, index_b;
    for (std::size_t j = 0; j < b.size(); ++j) index_b.emplace(b[j], int(j));
    for (std::size_t i = 0; i < a.size(); ++i) {
        index_a.emplace(a[i], int(i));
        const auto it = index_b.find(a[i]);
        if (it == index_b.end())
            d.only_in_a.push_back(a[i]);
        else
            common.emplace_back(int(i), it->second);
    }
    for (const std::string& name : b)
        if (!index_a.count(name)) d.only_in_b.push_back(name);
    for (std::size_t k = 1; k < common.size(); ++k)
        if (common[k].second < common[k - 1].second) d.same_order = false;
    return common;
}

void finish(SceneDiff& d) {
    d.within_tolerance = d.only_in_a.empty() && d.only_in_b.empty();
    for (const PartDiff& p : d.parts) {
        d.max_transform_diff = std::max(d.max_transform_diff, p.transform_diff);
        if (p.vertex_distance > 0)
            d.max_vertex_distance = std::max(d.max_vertex_distance, p.vertex_distance);
        if (!p.within_tolerance) d.within_tolerance = false;
    }
}

}  // namespace

std::uint64_t geometry_hash(const io::Mesh& mesh) {
    std::uint64_t h = kFnvOffset;
    fnv_u64(h, std::uint64_t(mesh.positions.rows()));
    fnv_u64(h, std::uint64_t(mesh.triangles.rows()));
    for (Eigen::Index r = 0; r < mesh.positions.rows(); ++r)
        for (int c = 0; c < 3; ++c) {
            std::uint32_t bits;
            const float v = mesh.positions(r, c) == 0.0f ? 0.0f : mesh.positions(r, c);  // -0 == +0
            std::memcpy(&bits, &v, 4);
            fnv_u64(h, bits);
        }
    for (Eigen::Index r = 0; r < mesh.triangles.rows(); ++r)
        for (int c = 0; c < 3; ++c) fnv_u64(h, mesh.triangles(r, c));
    return h;
}

SceneDiff diff_scenes(const io::Scene& a, const io::Scene& b, const SceneDiffOptions& options) {
    SceneDiff d;
    std::vector<std::string> na, nb;
    for (const io::Part& p : a.parts) na.push_back(p.name);
    for (const io::Part& p : b.parts) nb.push_back(p.name);
    for (const auto& [i, j] : match_names(na, nb, d)) {
        const io::Part& pa = a.parts[std::size_t(i)];
        const io::Part& pb = b.parts[std::size_t(j)];
        PartDiff p;
        p.name = pa.name;
        p.index_a = i;
        p.index_b = j;
        p.transform_diff = (pa.transform - pb.transform).cwiseAbs().maxCoeff();
        p.hash_a = geometry_hash(pa.mesh);
        p.hash_b = geometry_hash(pb.mesh);
        p.same_topology = same_topology(pa.mesh, pb.mesh);
        p.vertex_distance = p.same_topology ? vertex_distance(pa, pb) : -1.0;
        p.within_tolerance = (p.hash_a == p.hash_b && p.transform_diff <= options.tolerance) ||
                             (p.same_topology && p.vertex_distance <= options.tolerance);
        d.parts.push_back(p);
    }
    finish(d);
    return d;
}

SceneDiff diff_assembly_reports(const io::AssemblyReport& a, const io::AssemblyReport& b,
                                const SceneDiffOptions& options) {
    SceneDiff d;
    d.same_model = a.model == b.model;
    std::vector<std::string> na, nb;
    for (const auto& p : a.parts) na.push_back(p.name);
    for (const auto& p : b.parts) nb.push_back(p.name);
    for (const auto& [i, j] : match_names(na, nb, d)) {
        const auto& pa = a.parts[std::size_t(i)];
        const auto& pb = b.parts[std::size_t(j)];
        PartDiff p;
        p.name = pa.name;
        p.index_a = i;
        p.index_b = j;
        p.transform_diff = (pa.matrix - pb.matrix).cwiseAbs().maxCoeff();
        p.class_a = pa.class_id;
        p.class_b = pb.class_id;
        p.within_tolerance = p.transform_diff <= options.tolerance && p.class_a == p.class_b;
        d.parts.push_back(p);
    }
    finish(d);
    return d;
}

std::string scene_diff_json(const SceneDiff& d, const SceneDiffOptions& options) {
    nlohmann::ordered_json j;
    j["within_tolerance"] = d.within_tolerance;
    j["tolerance"] = options.tolerance;
    j["only_in_a"] = d.only_in_a;
    j["only_in_b"] = d.only_in_b;
    j["same_order"] = d.same_order;
    j["max_transform_diff"] = d.max_transform_diff;
    j["max_vertex_distance"] = d.max_vertex_distance;
    j["parts"] = nlohmann::ordered_json::array();
    for (const PartDiff& p : d.parts) {
        nlohmann::ordered_json e;
        e["name"] = p.name;
        e["index_a"] = p.index_a;
        e["index_b"] = p.index_b;
        e["transform_diff"] = p.transform_diff;
        e["hash_a"] = hex(p.hash_a);
        e["hash_b"] = hex(p.hash_b);
        e["same_topology"] = p.same_topology;
        e["vertex_distance"] = p.vertex_distance;
        e["class_a"] = p.class_a;
        e["class_b"] = p.class_b;
        e["within_tolerance"] = p.within_tolerance;
        j["parts"].push_back(e);
    }
    return j.dump(2) + "\n";
}

std::string scene_diff_text(const SceneDiff& d, const SceneDiffOptions& options) {
    std::string out;
    for (const auto& n : d.only_in_a) out += fmt::format("only in A: part '{}'\n", n);
    for (const auto& n : d.only_in_b) out += fmt::format("only in B: part '{}'\n", n);
    if (!d.same_order) out += "part order differs (not counted as a difference)\n";
    std::size_t differing = 0;
    for (const PartDiff& p : d.parts) {
        if (p.within_tolerance) continue;
        ++differing;
        std::string what =
            fmt::format("part '{}': transform diff {:.3g}", p.name, p.transform_diff);
        if (p.hash_a != p.hash_b)
            what += fmt::format(", geometry {} vs {}", hex(p.hash_a), hex(p.hash_b));
        if (!p.same_topology)
            what += ", different topology";
        else if (p.vertex_distance > 0)
            what += fmt::format(", vertex distance {:.3g}", p.vertex_distance);
        if (p.class_a != p.class_b) what += fmt::format(", class {} vs {}", p.class_a, p.class_b);
        out += what + "\n";
    }
    out += fmt::format(
        "{} common parts, {} differing; max transform diff {:.3g}, max vertex distance {:.3g}\n",
        d.parts.size(), differing, d.max_transform_diff, d.max_vertex_distance);
    out += fmt::format("result: {} tolerance ({:g})\n", d.within_tolerance ? "within" : "outside",
                       options.tolerance);
    return out;
}

}  // namespace partasm::pipeline
