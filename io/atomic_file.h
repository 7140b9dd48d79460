// Writing files so that readers never see a partial one: temporary file in the same folder,
// flushed, then renamed over the target.
#pragma once

#include <string>
#include <string_view>

namespace partasm::io {

/// Writes bytes to path atomically. Throws Error(output) naming the path on failure, and leaves
/// neither the target nor a temporary file behind.
void write_file_atomic(const std::string& path, std::string_view bytes);

/// A text output a user names (`--report PATH`): "-" writes it to standard output, any other path
/// as write_file_atomic. Throws Error(output) when it cannot be written.
void write_text_output(const std::string& path, std::string_view text);

/// A file that another library writes by name (HDF5, ...), published atomically: write it at
/// temp_path() (a hidden name in the target's folder), then commit() flushes it to disk and renames
/// it over the target. Destroyed without commit(), it removes the temporary file.
class StagedFile {
public:
    explicit StagedFile(std::string path);
    ~StagedFile();
    StagedFile(const StagedFile&) = delete;
    StagedFile& operator=(const StagedFile&) = delete;

    const std::string& temp_path() const { return temp_; }
    /// fsync + rename. Throws Error(output) "<path>: cannot write: <why>".
    void commit();

private:
    std::string path_, temp_;
    bool committed_ = false;
};

/// Reads a whole file. Throws Error(input) "<path>: cannot open" / "<path>: is a directory".
std::string read_file(const std::string& path);

}  // namespace partasm::io
