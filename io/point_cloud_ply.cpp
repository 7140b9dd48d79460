// Writing point clouds as binary little-endian PLY.
#include "io/point_cloud_ply.h"

#include <cstring>
#include <sstream>

#include "io/atomic_file.h"
#include "io/error.h"

namespace partasm::io {

namespace {

template <class T>
void put(std::string& out, T value) {
    static_assert(std::is_trivially_copyable_v<T>);
    char bytes[sizeof(T)];
    std::memcpy(bytes, &value, sizeof(T));  // x86-64 and aarch64 are little endian
    out.append(bytes, sizeof(T));
}

std::string one_line(std::string s) {
    for (char& c : s)
        if (c == '\n' || c == '\r') c = ' ';
    return s;
}

}  // namespace

void write_point_cloud_ply(const std::string& path, const PointCloud& cloud) {
    const Eigen::Index n = cloud.points.rows();
    const bool normals = cloud.normals.rows() > 0;
    const bool ids = !cloud.part_id.empty();
    PARTASM_ASSERT(!normals || cloud.normals.rows() == n,
                   "write_point_cloud_ply: one normal per point");
    PARTASM_ASSERT(!ids || Eigen::Index(cloud.part_id.size()) == n,
                   "write_point_cloud_ply: one part id per point");

    std::string out = "ply\nformat binary_little_endian 1.0\n";
    for (const std::string& c : cloud.comments) out += "comment " + one_line(c) + "\n";
    for (std::size_t k = 0; k < cloud.part_names.size(); ++k)
        out += "comment part " + std::to_string(k) + " " + one_line(cloud.part_names[k]) + "\n";
    out += "element vertex " + std::to_string(n) + "\n";
    out += "property float x\nproperty float y\nproperty float z\n";
    if (normals) out += "property float nx\nproperty float ny\nproperty float nz\n";
    if (ids) out += "property int part_id\n";
    out += "end_header\n";
    out.reserve(out.size() + std::size_t(n) * 28);
    for (Eigen::Index i = 0; i < n; ++i) {
        for (int k = 0; k < 3; ++k) put(out, cloud.points(i, k));
        if (normals)
            for (int k = 0; k < 3; ++k) put(out, cloud.normals(i, k));
        if (ids) put(out, cloud.part_id[std::size_t(i)]);
    }
    write_file_atomic(path, out);
}

PointCloud read_point_cloud_ply(const std::string& path) {
    const std::string bytes = read_file(path);
    auto fail = [&](const std::string& what) {
        return Error(ErrorKind::format, path + ": " + what);
    };
    const std::size_t end = bytes.find("end_header\n");
    if (bytes.rfind("ply\n", 0) != 0 || end == std::string::npos) throw fail("not a PLY file");
    std::istringstream header(bytes.substr(0, end));
    std::string line, format;
    Eigen::Index count = -1;
    struct Property {
        std::string name;
        bool is_float;
    };
    std::vector<Property> props;
    bool in_vertex = false;
    while (std::getline(header, line)) {
        std::istringstream ls(line);
        std::string word;
        ls >> word;
        if (word == "format") {
            ls >> format;
        } else if (word == "element") {
            std::string name;
            ls >> name;
            in_vertex = name == "vertex";
            if (in_vertex)
                ls >> count;
            else
                throw fail("only a vertex element is supported");
        } else if (word == "property" && in_vertex) {
            std::string type, name;
            ls >> type >> name;
            if (type == "float" || type == "float32")
                props.push_back({name, true});
            else if (type == "int" || type == "int32")
                props.push_back({name, false});
            else
                throw fail("unsupported property type '" + type + "'");
        }
    }
    if (count < 0) throw fail("no vertex element");
    if (format != "binary_little_endian" && format != "ascii")
        throw fail("unsupported format '" + format + "'");
    auto index_of = [&](const std::string& name) {
        for (std::size_t k = 0; k < props.size(); ++k)
            if (props[k].name == name) return int(k);
        return -1;
    };
    const int ix = index_of("x"), iy = index_of("y"), iz = index_of("z");
    const int inx = index_of("nx"), iny = index_of("ny"), inz = index_of("nz"),
              iid = index_of("part_id");
    if (ix < 0 || iy < 0 || iz < 0) throw fail("no x, y, z properties");
    const bool normals = inx >= 0 && iny >= 0 && inz >= 0;

    PointCloud cloud;
    cloud.points.resize(count, 3);
    if (normals) cloud.normals.resize(count, 3);
    if (iid >= 0) cloud.part_id.resize(std::size_t(count));
    std::vector<double> values(props.size());
    std::size_t pos = end + std::strlen("end_header\n");
    std::istringstream ascii(format == "ascii" ? bytes.substr(pos) : std::string());
    for (Eigen::Index i = 0; i < count; ++i) {
        for (std::size_t k = 0; k < props.size(); ++k) {
            if (format == "ascii") {
                if (!(ascii >> values[k])) throw fail("truncated vertex data");
            } else {
                if (pos + 4 > bytes.size()) throw fail("truncated vertex data");
                if (props[k].is_float) {
                    float f;
                    std::memcpy(&f, bytes.data() + pos, 4);
                    values[k] = f;
                } else {
                    std::int32_t v;
                    std::memcpy(&v, bytes.data() + pos, 4);
                    values[k] = v;
                }
                pos += 4;
            }
        }
        cloud.points.row(i) << float(values[std::size_t(ix)]), float(values[std::size_t(iy)]),
            float(values[std::size_t(iz)]);
        if (normals)
            cloud.normals.row(i) << float(values[std::size_t(inx)]),
                float(values[std::size_t(iny)]), float(values[std::size_t(inz)]);
        if (iid >= 0) cloud.part_id[std::size_t(i)] = std::int32_t(values[std::size_t(iid)]);
    }
    return cloud;
}

}  // namespace partasm::io
