// Atomic file writes (temporary file, fsync, rename) and whole-file reads.
#include "io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "io/error.h"

namespace partasm::io {

namespace fs = std::filesystem;

namespace {

// A hidden temporary name in the target's folder, unique within the process.
std::string temp_path_for(const std::string& path) {
    static std::atomic<unsigned> counter{0};
    const fs::path target(path);
    const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
    // Appended piece by piece: `"." + std::string&&` trips GCC 12's false -Wrestrict (PR 105329).
    std::string name = ".";
    name += target.filename().string();
    name += ".tmp.";
    name += std::to_string(::getpid());
    name += '.';
    name += std::to_string(counter++);
    return (dir / name).string();
}

}  // namespace

StagedFile::StagedFile(std::string path) : path_(std::move(path)), temp_(temp_path_for(path_)) {}

StagedFile::~StagedFile() {
    if (!committed_) ::unlink(temp_.c_str());
}

void StagedFile::commit() {
    const int fd = ::open(temp_.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd >= 0) {
        ::fsync(fd);
        ::close(fd);
    }
    if (::rename(temp_.c_str(), path_.c_str()) != 0)
        throw Error(ErrorKind::output, path_ + ": cannot write: " + std::strerror(errno));
    committed_ = true;
}

void write_file_atomic(const std::string& path, std::string_view bytes) {
    const fs::path target(path);
    const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
        throw Error(ErrorKind::output, path + ": folder '" + dir.string() + "' does not exist");
    if (fs::is_directory(target, ec)) throw Error(ErrorKind::output, path + ": is a directory");
    const std::string tmp = temp_path_for(path);
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (fd < 0) throw Error(ErrorKind::output, path + ": cannot write: " + std::strerror(errno));
    const char* p = bytes.data();
    std::size_t left = bytes.size();
    while (left > 0) {
        const ssize_t n = ::write(fd, p, left);
        if (n < 0) {
            if (errno == EINTR) continue;
            const std::string why = std::strerror(errno);
            ::close(fd);
            ::unlink(tmp.c_str());
            throw Error(ErrorKind::output, path + ": cannot write: " + why);
        }
        p += n;
        left -= static_cast<std::size_t>(n);
    }
    if (::fsync(fd) != 0 || ::close(fd) != 0) {
        const std::string why = std::strerror(errno);
        ::unlink(tmp.c_str());
        throw Error(ErrorKind::output, path + ": cannot write: " + why);
    }
    if (::rename(tmp.c_str(), path.c_str()) != 0) {
        const std::string why = std::strerror(errno);
        ::unlink(tmp.c_str());
        throw Error(ErrorKind::output, path + ": cannot write: " + why);
    }
}

std::string read_file(const std::string& path) {
    std::error_code ec;
    if (fs::is_directory(path, ec)) throw Error(ErrorKind::input, path + ": is a directory");
    if (!fs::exists(path, ec)) throw Error(ErrorKind::input, path + ": no such file");
    std::ifstream f(path, std::ios::binary | std::ios::ate);
    if (!f) throw Error(ErrorKind::input, path + ": cannot open");
    // One allocation of the file's size and one read (a stringstream grows and copies its buffer
    // over and over: 40 ms for a 3 MB model file on the build machine, where page faults are dear).
    const std::streamoff size = f.tellg();
    if (size > 0) {
        std::string out(static_cast<std::size_t>(size), '\0');
        f.seekg(0);
        f.read(out.data(), size);
        if (f.bad() || f.gcount() != size) throw Error(ErrorKind::input, path + ": read error");
        // A file that grew while being read: the rest follows.
        if (f.peek() == std::char_traits<char>::eof()) return out;
        std::ostringstream rest;
        rest << f.rdbuf();
        return out + rest.str();
    }
    // Size unknown (pipes, /proc files): read to the end.
    f.clear();
    f.seekg(0);
    std::ostringstream ss;
    ss << f.rdbuf();
    if (f.bad()) throw Error(ErrorKind::input, path + ": read error");
    return ss.str();
}

void write_text_output(const std::string& path, std::string_view text) {
    if (path != "-") return write_file_atomic(path, text);
    if (std::fwrite(text.data(), 1, text.size(), stdout) != text.size() || std::fflush(stdout) != 0)
        throw Error(ErrorKind::output, "standard output: cannot write");
}

}  // namespace partasm::io
