// Expanding preprocess inputs (files, folders, list files, PartNet folders) into items.
#include "pipeline/batch/preprocess_inputs.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <spdlog/spdlog.h>

#include "io/atomic_file.h"
#include "io/error.h"
#include "io/import.h"
#include "io/partnet.h"
#include "io/sh3f_library.h"

namespace partasm::pipeline {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

bool is_synth_manifest(const fs::path& file) {
    std::error_code ec;
    if (!fs::is_regular_file(file, ec)) return false;
    try {
        const json j = json::parse(io::read_file(file.string()));
        return j.is_object() && j.contains("shapes") && j["shapes"].is_array() &&
               j.contains("generator");
    } catch (const std::exception&) {
        return false;
    }
}

void add_synth(const fs::path& manifest, std::vector<InputItem>& out) {
    json j;
    try {
        j = json::parse(io::read_file(manifest.string()));
        for (const json& s : j.at("shapes")) {
            InputItem item;
            item.path = (manifest.parent_path() / s.at("file").get<std::string>()).string();
            item.id = s.contains("id") ? s.at("id").get<std::string>()
                                       : fs::path(item.path).stem().string();
            item.category = s.value("category", "");
            item.split = s.value("split", "");
            out.push_back(std::move(item));
        }
    } catch (const json::exception& e) {
        throw Error(ErrorKind::format, manifest.string() + ": " + e.what());
    }
}

std::string lower_ext(const fs::path& p) {
    std::string e = p.extension().string();
    std::transform(e.begin(), e.end(), e.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    return e;
}

void add_list(const fs::path& list, std::vector<InputItem>& out);

void add_folder(const fs::path& root, const fs::path& dir, std::vector<InputItem>& out) {
    if (io::is_partnet_dir(dir.string())) {
        InputItem item;
        item.kind = InputItem::Kind::partnet;
        item.path = dir.string();
        item.id = dir.filename().string();
        out.push_back(std::move(item));
        return;
    }
    if (is_synth_manifest(dir / "manifest.json")) {
        add_synth(dir / "manifest.json", out);
        return;
    }
    std::vector<fs::directory_entry> entries;
    for (const auto& e : fs::directory_iterator(dir)) entries.push_back(e);
    std::sort(entries.begin(), entries.end(), [](const auto& a, const auto& b) {
        return a.path().filename() < b.path().filename();
    });
    for (const auto& e : entries) {
        const std::string name = e.path().filename().string();
        if (!name.empty() && name[0] == '.') continue;  // hidden files, our own temporaries
        std::error_code ec;
        if (e.is_directory(ec)) {
            add_folder(root, e.path(), out);
        } else if (e.is_regular_file(ec) && (io::is_importable_extension(lower_ext(e.path())) ||
                                             io::is_sh3f_path(e.path().string()))) {
            InputItem item;
            item.path = e.path().string();
            fs::path rel = e.path().lexically_relative(root);
            rel.replace_extension();
            item.id = rel.generic_string();
            if (e.path().parent_path() != root)
                item.category = e.path().parent_path().filename().string();
            out.push_back(std::move(item));
        }
    }
}

void add_argument(const fs::path& arg, std::vector<InputItem>& out) {
    std::error_code ec;
    std::string library;
    int entry = 0;
    if (io::split_sh3f_address(arg.string(), library, entry)) {
        // One entry of a library ("LIB.sh3f#N"); expand_libraries fills in the rest.
        InputItem item;
        item.path = arg.string();
        item.id = fs::path(library).stem().string() + "/" + std::to_string(entry);
        out.push_back(std::move(item));
        return;
    }
    if (!fs::exists(arg, ec))
        throw Error(ErrorKind::input, arg.string() + ": no such file or folder");
    if (fs::is_directory(arg, ec)) {
        add_folder(arg, arg, out);
        return;
    }
    const std::string ext = lower_ext(arg);
    if (arg.filename() == "manifest.json" && is_synth_manifest(arg)) {
        add_synth(arg, out);
    } else if (ext == ".txt" || ext == ".list") {
        add_list(arg, out);
    } else {
        InputItem item;
        item.path = arg.string();
        item.id = arg.stem().string();
        out.push_back(std::move(item));
    }
}

void add_list(const fs::path& list, std::vector<InputItem>& out) {
    std::istringstream in(io::read_file(list.string()));
    std::string line;
    while (std::getline(in, line)) {
        // '#' starts a comment at the start of a line or after a blank: "LIB.sh3f#3" is an entry.
        for (std::size_t hash = line.find('#'); hash != std::string::npos;
             hash = line.find('#', hash + 1)) {
            if (hash == 0 || line[hash - 1] == ' ' || line[hash - 1] == '\t') {
                line.erase(hash);
                break;
            }
        }
        while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
        std::size_t start = line.find_first_not_of(' ');
        if (start == std::string::npos) continue;
        line.erase(0, start);
        std::vector<std::string> fields;
        std::istringstream fl(line);
        for (std::string f; std::getline(fl, f, '\t');) fields.push_back(f);
        fs::path p(fields[0]);
        if (p.is_relative()) p = list.parent_path() / p;
        const std::size_t before = out.size();
        add_argument(p, out);
        for (std::size_t i = before; i < out.size(); ++i) {
            if (fields.size() > 1 && !fields[1].empty()) out[i].category = fields[1];
            if (fields.size() > 2 && !fields[2].empty()) out[i].split = fields[2];
        }
    }
}

/// Replaces each item naming a furniture library by its entries (header: "a furniture library").
std::vector<InputItem> expand_libraries(std::vector<InputItem> items,
                                        const DiscoverOptions& options) {
    std::vector<InputItem> out;
    for (InputItem& item : items) {
        std::string address_library;
        int address_entry = 0;
        const bool address = item.kind == InputItem::Kind::model &&
                             io::split_sh3f_address(item.path, address_library, address_entry);
        if (!address && (item.kind != InputItem::Kind::model || !io::is_sh3f_path(item.path) ||
                         !fs::is_regular_file(item.path))) {
            out.push_back(std::move(item));
            continue;
        }
        const std::string file = address ? address_library : item.path;
        std::shared_ptr<const io::Sh3fLibrary> lib;
        try {
            lib = io::open_sh3f_library(file);
        } catch (const Error& e) {
            spdlog::warn("{}", e.what());
            out.push_back(std::move(item));  // fails again on import, and is recorded
            continue;
        }
        const io::Sh3fCatalog& c = lib->catalog();
        const std::string stem = fs::path(file).stem().string();
        std::size_t left_out = 0;
        for (const io::Sh3fEntry& e : c.entries) {
            if (address && e.index != address_entry) continue;
            // An entry named on its own is kept whatever its category.
            if (!address && e.category.empty() && !options.all_categories) {
                ++left_out;
                continue;
            }
            InputItem x;
            x.path = file + "#" + std::to_string(e.index);
            const auto hash = e.id.rfind('#');
            const std::string local = e.id.empty() ? "entry" + std::to_string(e.index)
                                      : hash == std::string::npos ? e.id
                                                                  : e.id.substr(hash + 1);
            x.id = stem + "/" + local;
            // A library found in a folder has that folder's name as category; ours wins, and an
            // entry outside ours is "other". An entry of a list file keeps the list's category
            // column.
            x.category = address && !item.category.empty() ? item.category
                         : e.category.empty()              ? std::string(io::kOtherCategory)
                                                           : e.category;
            const std::string split_key =
                e.id.empty() ? stem + "#" + std::to_string(e.index) : e.id;
            x.split = item.split.empty() ? io::split_for_shape_id(split_key) : item.split;
            x.attribution = {
                fs::path(file).filename().string(), e.index, e.id, e.name, e.creator, c.license};
            out.push_back(std::move(x));
        }
        if (address) {
            if (!c.find(address_entry))
                out.push_back(std::move(item));  // fails on import: "no entry N"
            continue;
        }
        spdlog::info(
            "{}: {} of {} entries{}", item.path, c.entries.size() - left_out, c.entries.size(),
            left_out ? " (the rest are outside our categories; --all-categories keeps them)" : "");
    }
    return out;
}

}  // namespace

std::vector<InputItem> discover_inputs(const std::vector<std::string>& arguments,
                                       const DiscoverOptions& options) {
    std::vector<InputItem> out;
    for (const std::string& a : arguments) add_argument(fs::path(a), out);
    out = expand_libraries(std::move(out), options);
    std::map<std::string, int> seen;
    for (InputItem& item : out) {
        if (!options.category.empty()) item.category = options.category;
        if (item.split != "" && item.split != "train" && item.split != "val" &&
            item.split != "test")
            throw Error(ErrorKind::format,
                        item.path + ": split '" + item.split + "' is not train, val or test");
        const int n = ++seen[item.id];
        if (n > 1) {
            std::string id = item.id + "_" + std::to_string(n);
            while (seen.count(id)) id += "_";
            seen[id] = 1;
            item.id = id;
        }
    }
    return out;
}

}  // namespace partasm::pipeline
