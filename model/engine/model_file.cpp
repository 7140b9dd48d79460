// read_model_file (model/engine/model_file.h): the torch-free half of loading a model file.
#include <fmt/format.h>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>

#include "io/atomic_file.h"
#include "io/dataset.h"
#include "io/error.h"
#include "io/sha256.h"
#include "model/engine/model_file.h"

namespace partasm::model {
namespace fs = std::filesystem;

namespace {

// The weights file mapped read-only with its pages populated in one go: no copy into a fresh
// buffer (page faults are what reading a 3 MB file costs on a VM: 11 ms against about 1 ms).
// Anything unusual (not a regular file, empty, mmap refused) reads it with io::read_file, which
// also gives the usual errors.
class WeightsBytes {
public:
    explicit WeightsBytes(const std::string& path) {
        const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
        struct stat st {};
        if (fd >= 0 && ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode) && st.st_size > 0) {
            void* p = ::mmap(nullptr, static_cast<std::size_t>(st.st_size), PROT_READ,
                             MAP_PRIVATE | MAP_POPULATE, fd, 0);
            if (p != MAP_FAILED) {
                map_ = p;
                size_ = static_cast<std::size_t>(st.st_size);
            }
        }
        if (fd >= 0) ::close(fd);
        if (!map_) copy_ = io::read_file(path);
    }
    ~WeightsBytes() {
        if (map_) ::munmap(map_, size_);
    }
    WeightsBytes(const WeightsBytes&) = delete;
    WeightsBytes& operator=(const WeightsBytes&) = delete;
    std::string_view view() const {
        return map_ ? std::string_view(static_cast<const char*>(map_), size_) : copy_;
    }

private:
    void* map_ = nullptr;
    std::size_t size_ = 0;
    std::string copy_;
};

}  // namespace

io::SafetensorsFile read_weights_file(const std::filesystem::path& json_path,
                                      const nlohmann::json& info, const std::string& default_name,
                                      std::string* weights_path) {
    const std::string what = json_path.string();
    const std::string weights_name = info.value("weights", default_name);
    if (weights_name.find('/') != std::string::npos || weights_name.find('\\') != std::string::npos)
        throw Error(ErrorKind::format,
                    fmt::format("{}: weights '{}' must be a file next to it", what, weights_name));
    const std::string path = (json_path.parent_path() / weights_name).string();
    if (weights_path) *weights_path = path;
    const WeightsBytes file(path);
    const std::string_view bytes = file.view();
    const std::string sha = info.value("weights_sha256", "");
    if (!sha.empty() && sha != io::sha256_hex(bytes))
        throw Error(ErrorKind::format,
                    fmt::format("{}: SHA-256 does not match model.json (corrupt or replaced)", path));
    return io::decode_safetensors(bytes, path);
}

namespace {

ModelFileContents read_model_file_checked(const std::string& path) {
    fs::path json_path = path;
    if (fs::is_directory(json_path)) json_path /= "model.json";
    const std::string what = json_path.string();
    const std::string text = io::read_file(what);
    ModelFileContents out;
    out.json_path = what;
    out.info = nlohmann::json::parse(text, nullptr, false);
    if (out.info.is_discarded() || !out.info.is_object())
        throw Error(ErrorKind::format, fmt::format("{}: not a JSON object", what));
    if (out.info.value("format", "") != "partasm-model")
        throw Error(ErrorKind::format,
                    fmt::format("{}: not a partasm model file (format tag)", what));
    if (out.info.value("format_version", 0) != 1)
        throw Error(ErrorKind::format,
                    fmt::format("{}: format_version {} is not supported (expected {})", what,
                                out.info.value("format_version", 0), 1));
    if (!out.info.contains("architecture"))
        throw Error(ErrorKind::format, fmt::format("{}: no architecture", what));
    try {
        out.config = model_config_from_json(out.info["architecture"]);
    } catch (const Error& e) {
        throw Error(ErrorKind::format, fmt::format("{}: {}", what, e.what()));
    }
    out.tensors = read_weights_file(json_path, out.info, "model.safetensors", &out.weights_path);
    out.inprocess = out.info.value("stage", "assembly") == "inprocess";
    return out;
}

}  // namespace

ModelFileContents read_model_file(const std::string& path) {
    try {
        return read_model_file_checked(path);
    } catch (const nlohmann::json::exception& e) {
        // A field of the wrong JSON type ("format_version": "1", "stage": 3).
        fs::path json_path = path;
        if (fs::is_directory(json_path)) json_path /= "model.json";
        throw Error(ErrorKind::format, json_path.string() + ": " + e.what());
    }
}

}  // namespace partasm::model
