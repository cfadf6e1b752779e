// silo/io/text_output.hpp's file writer: the exporters' atomic write, with the folder made first.
#include "silo/io/text_output.hpp"

#include "atomic_file.hpp"

#include <filesystem>

namespace silo::io {

bool write_file_atomic(const std::string& path, std::string_view data, std::string& error) {
    std::error_code ec;
    if (const std::filesystem::path parent = std::filesystem::path(path).parent_path(); !parent.empty())
        std::filesystem::create_directories(parent, ec);
    return detail::write_file_atomic(path, data, error);
}

} // namespace silo::io
