// Reading PartNet's annotation layout (result.json, objs/) into scenes.
#include "io/partnet.h"

#include <algorithm>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>

#include "io/atomic_file.h"
#include "io/error.h"

namespace partasm::io {

namespace fs = std::filesystem;
using nlohmann::json;

bool is_partnet_dir(const std::string& dir) {
    std::error_code ec;
    return fs::is_regular_file(fs::path(dir) / "result_after_merging.json", ec) &&
           fs::is_directory(fs::path(dir) / "objs", ec);
}

namespace {

void collect_leaves(const json& node, std::vector<const json*>& leaves, const std::string& ctx) {
    if (!node.is_object())
        throw Error(ErrorKind::format, ctx + ": hierarchy node is not an object");
    const auto children = node.find("children");
    if (children != node.end() && children->is_array() && !children->empty()) {
        for (const json& c : *children) collect_leaves(c, leaves, ctx);
        return;
    }
    leaves.push_back(&node);
}

}  // namespace

PartNetShape import_partnet(const std::string& dir, const ImportOptions& options) {
    const fs::path base(dir);
    const std::string hierarchy_path = (base / "result_after_merging.json").string();
    json root;
    try {
        root = json::parse(read_file(hierarchy_path));
    } catch (const json::exception& e) {
        throw Error(ErrorKind::format, hierarchy_path + ": " + e.what());
    }
    if (root.is_array()) {
        if (root.empty()) throw Error(ErrorKind::format, hierarchy_path + ": empty hierarchy");
        root = root.front();
    }
    std::vector<const json*> leaves;
    collect_leaves(root, leaves, hierarchy_path);

    PartNetShape out;
    out.anno_id =
        base.filename().empty() ? base.parent_path().filename().string() : base.filename().string();
    out.category = root.value("name", "");
    std::transform(out.category.begin(), out.category.end(), out.category.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    Scene& scene = out.scene;
    scene.source = dir;
    scene.base_dir = fs::absolute(base / "objs").string();
    scene.format = "partnet";
    ImportOptions per_file = options;
    per_file.split = SplitPolicy::node;
    std::set<std::string> used;
    for (const json* leaf : leaves) {
        const auto objs = leaf->find("objs");
        if (objs == leaf->end() || !objs->is_array() || objs->empty()) continue;
        Part part;
        part.label = leaf->value("name", "");
        std::string name = part.label.empty() ? "part" : part.label;
        if (leaf->contains("id") && (*leaf)["id"].is_number_integer())
            name += "_" + std::to_string((*leaf)["id"].get<long long>());
        part.name = name;
        for (int k = 1; used.count(part.name); ++k) part.name = name + "_" + std::to_string(k);
        used.insert(part.name);
        for (const json& o : *objs) {
            if (!o.is_string())
                throw Error(ErrorKind::format, hierarchy_path + ": obj name is not a string");
            const std::string file = (base / "objs" / (o.get<std::string>() + ".obj")).string();
            if (part.source.empty()) part.source = file;
            const Scene one = with_context(dir, [&] { return import_scene(file, per_file); });
            for (const Part& p : one.parts) append_part_mesh(part, p, p.transform);
        }
        part.materials.clear();
        if (part.mesh.triangle_count() == 0) continue;
        if (part.mesh.triangle_count() > options.max_triangles_per_part)
            throw Error(ErrorKind::input, dir + ": part '" + part.name + "' has " +
                                              std::to_string(part.mesh.triangle_count()) +
                                              " triangles, over the limit");
        scene.parts.push_back(std::move(part));
    }
    if (scene.parts.empty())
        throw Error(ErrorKind::format, hierarchy_path + ": no leaf part with geometry");
    return out;
}

}  // namespace partasm::io
