// Reading and writing the assembly report JSON of `partasm assemble --report`.
#include "io/assembly_report.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

#include "io/atomic_file.h"
#include "io/error.h"

namespace partasm::io {

namespace {

Error bad(const std::string& what, const std::string& msg) {
    return Error(ErrorKind::format, what + ": " + msg);
}

Eigen::Matrix4d parse_matrix(const nlohmann::ordered_json& j, const std::string& what) {
    if (!j.is_array() || j.size() != 4) throw bad(what, "matrix is not 4 rows");
    Eigen::Matrix4d m;
    for (int r = 0; r < 4; ++r) {
        const auto& row = j[std::size_t(r)];
        if (!row.is_array() || row.size() != 4) throw bad(what, "matrix row is not 4 numbers");
        for (int c = 0; c < 4; ++c) {
            const auto& v = row[std::size_t(c)];
            if (!v.is_number()) throw bad(what, "matrix entry is not a number");
            m(r, c) = v.get<double>();
            if (!std::isfinite(m(r, c))) throw bad(what, "matrix entry is not finite");
        }
    }
    return m;
}

nlohmann::ordered_json template_json(const TemplateSource& t) {
    return {{"id", t.id}, {"category", t.category}, {"cost", t.cost}, {"unlike", t.unlike}};
}

}  // namespace

std::string assembly_report_json(const AssemblyReport& report) {
    nlohmann::ordered_json j;
    j["schema"] = kAssemblyReportSchema;
    j["model"] = report.model;
    if (report.source) j["template"] = template_json(*report.source);
    j["parts"] = nlohmann::ordered_json::array();
    for (const AssemblyReport::Part& p : report.parts) {
        nlohmann::ordered_json rows = nlohmann::ordered_json::array();
        for (int r = 0; r < 4; ++r)
            rows.push_back({p.matrix(r, 0), p.matrix(r, 1), p.matrix(r, 2), p.matrix(r, 3)});
        j["parts"].push_back({{"name", p.name}, {"matrix", rows}, {"class", p.class_id}});
    }
    const auto candidate_json = [](const AssemblyReport::Candidate& k) {
        nlohmann::ordered_json c{{"penetrating_pairs", k.penetrating_pairs},
                                 {"contact_pairs", k.contact_pairs},
                                 {"components", k.components},
                                 {"asymmetry", k.asymmetry},
                                 {"agreement", k.agreement},
                                 {"mean_gap", k.mean_gap},
                                 {"max_gap", k.max_gap},
                                 {"max_penetration", k.max_penetration}};
        if (k.source) c["template"] = template_json(*k.source);
        return c;
    };
    if (!report.selection.candidates.empty()) {
        nlohmann::ordered_json c = nlohmann::ordered_json::array();
        for (const AssemblyReport::Candidate& k : report.selection.candidates)
            c.push_back(candidate_json(k));
        j["selection"] = {{"rule", report.selection.rule},
                          {"chosen", report.selection.chosen},
                          {"candidates", c}};
    }
    if (!report.refine.steps.empty()) {
        const AssemblyReport::Refine& f = report.refine;
        j["refine"] = {{"steps", f.steps},
                       {"snapped", f.snapped},
                       {"contacts_closed", f.contacts_closed},
                       {"symmetrized", f.symmetrized},
                       {"aligned", f.aligned},
                       {"floored", f.floored},
                       {"before", candidate_json(f.before)},
                       {"after", candidate_json(f.after)}};
    }
    nlohmann::ordered_json t = nlohmann::ordered_json::object();
    for (const auto& [stage, ms] : report.timings_ms) t[stage] = std::round(ms * 1000.0) / 1000.0;
    j["timings_ms"] = t;
    return j.dump(2) + "\n";
}

void write_assembly_report(const AssemblyReport& report, const std::string& path) {
    write_text_output(path, assembly_report_json(report));
}

namespace {

// A "template" object (the report's, or a candidate's). Throws Error(format) naming `what`.
TemplateSource parse_template(const nlohmann::ordered_json& t, const std::string& what) {
    if (!t.is_object() || !t.contains("id") || !t["id"].is_string() ||
        !t.value("category", nlohmann::ordered_json("")).is_string() ||
        !t.value("cost", nlohmann::ordered_json(0.0)).is_number() ||
        !t.value("unlike", nlohmann::ordered_json(false)).is_boolean())
        throw bad(what,
                  "\"template\" needs a string \"id\" (\"category\": a string, "
                  "\"cost\": a number, \"unlike\": true or false)");
    return TemplateSource{t["id"].get<std::string>(), t.value("category", std::string()),
                          t.value("cost", 0.0), t.value("unlike", false)};
}

AssemblyReport::Candidate parse_candidate(const nlohmann::ordered_json& c,
                                          const std::string& what) {
    if (!c.is_object()) throw bad(what, "a candidate's scores are not an object");
    AssemblyReport::Candidate k;
    try {
        k.penetrating_pairs = c.value("penetrating_pairs", 0);
        k.contact_pairs = c.value("contact_pairs", 0);
        k.components = c.value("components", 0);
        k.asymmetry = c.value("asymmetry", 0.0);
        k.agreement = c.value("agreement", 0.0);
        k.mean_gap = c.value("mean_gap", 0.0);
        k.max_gap = c.value("max_gap", 0.0);
        k.max_penetration = c.value("max_penetration", 0.0);
    } catch (const nlohmann::json::exception&) {
        throw bad(what, "a candidate score has the wrong type");
    }
    if (c.contains("template")) k.source = parse_template(c["template"], what + ": a candidate");
    return k;
}

}  // namespace

AssemblyReport parse_assembly_report(const std::string& text, const std::string& what) {
    nlohmann::ordered_json j;
    try {
        j = nlohmann::ordered_json::parse(text);
    } catch (const nlohmann::json::exception& e) {
        throw bad(what, std::string("not JSON: ") + e.what());
    }
    if (!j.is_object()) throw bad(what, "not a JSON object");
    if (!j.contains("schema") || j["schema"] != kAssemblyReportSchema)
        throw bad(what, std::string("schema is not \"") + kAssemblyReportSchema + "\"");
    AssemblyReport r;
    if (j.contains("model")) {
        if (!j["model"].is_string()) throw bad(what, "\"model\" is not a string");
        r.model = j["model"].get<std::string>();
    }
    if (j.contains("template")) r.source = parse_template(j["template"], what);
    if (!j.contains("parts") || !j["parts"].is_array())
        throw bad(what, "\"parts\" is not an array");
    std::set<std::string> names;
    for (const auto& p : j["parts"]) {
        if (!p.is_object() || !p.contains("name") || !p["name"].is_string())
            throw bad(what, "a part has no \"name\"");
        AssemblyReport::Part part;
        part.name = p["name"].get<std::string>();
        const std::string pw = what + ": part '" + part.name + "'";
        if (!names.insert(part.name).second) throw bad(pw, "repeated part name");
        if (!p.contains("matrix")) throw bad(pw, "no \"matrix\"");
        part.matrix = parse_matrix(p["matrix"], pw);
        if (p.contains("class")) {
            if (!p["class"].is_number_integer()) throw bad(pw, "\"class\" is not an integer");
            part.class_id = p["class"].get<int>();
        }
        r.parts.push_back(std::move(part));
    }
    if (j.contains("selection")) {
        const auto& sel = j["selection"];
        const bool ok = sel.is_object() && sel.contains("rule") && sel["rule"].is_string() &&
                        sel.contains("chosen") && sel["chosen"].is_number_integer() &&
                        sel.contains("candidates") && sel["candidates"].is_array();
        if (!ok) throw bad(what, "\"selection\" needs \"rule\", \"chosen\" and \"candidates\"");
        r.selection.rule = sel["rule"].get<std::string>();
        r.selection.chosen = sel["chosen"].get<int>();
        for (const auto& c : sel["candidates"]) {
            if (!c.is_object()) throw bad(what, "a selection candidate is not an object");
            r.selection.candidates.push_back(parse_candidate(c, what));
        }
        if (r.selection.chosen < 0 ||
            std::size_t(r.selection.chosen) >= r.selection.candidates.size())
            throw bad(what, "\"selection\": \"chosen\" is not one of the candidates");
    }
    if (j.contains("refine")) {
        const auto& f = j["refine"];
        if (!f.is_object() || !f.contains("steps") || !f["steps"].is_string())
            throw bad(what, "\"refine\" needs \"steps\"");
        try {
            r.refine.steps = f["steps"].get<std::string>();
            r.refine.snapped = f.value("snapped", 0);
            r.refine.contacts_closed = f.value("contacts_closed", 0);
            r.refine.symmetrized = f.value("symmetrized", 0);
            r.refine.floored = f.value("floored", 0);
            r.refine.aligned = f.value("aligned", 0);
        } catch (const nlohmann::json::exception&) {
            throw bad(what, "\"refine\": a count is not an integer");
        }
        if (f.contains("before")) r.refine.before = parse_candidate(f["before"], what);
        if (f.contains("after")) r.refine.after = parse_candidate(f["after"], what);
    }
    if (j.contains("timings_ms")) {
        if (!j["timings_ms"].is_object()) throw bad(what, "\"timings_ms\" is not an object");
        for (const auto& [k, v] : j["timings_ms"].items()) {
            if (!v.is_number()) throw bad(what, "timing '" + k + "' is not a number");
            r.timings_ms.emplace_back(k, v.get<double>());
        }
    }
    return r;
}

AssemblyReport read_assembly_report(const std::string& path) {
    return parse_assembly_report(read_file(path), path);
}

}  // namespace partasm::io
