// Opening motion files by extension (see silo/io/mocap_file.hpp).
#include "silo/io/mocap_file.hpp"

#include "silo/io/bvh.hpp"
#include "silo/io/asf_amc.hpp"

#include <algorithm>
#include <filesystem>
#include <system_error>

namespace fs = std::filesystem;

namespace silo::io {
namespace {

std::string lower_extension(const std::string& path) {
    std::string e = fs::path(path).extension().string();
    for (char& c : e)
        if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
    return e;
}

} // namespace

bool is_mocap_file_name(const std::string& path) {
    const std::string e = lower_extension(path);
    return e == ".bvh" || e == ".amc";
}

std::string find_asf_for(const std::string& amc_path) {
    const fs::path p(amc_path);
    const fs::path dir = p.has_parent_path() ? p.parent_path() : fs::path(".");
    const std::string stem = p.stem().string();
    const std::string subject = stem.substr(0, stem.find('_'));
    std::error_code ec;
    for (const char* ext : {".asf", ".ASF"}) {
        const fs::path cand = dir / (subject + ext);
        if (fs::is_regular_file(cand, ec)) return cand.string();
    }
    std::string only;
    int count = 0;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
        if (lower_extension(it->path().string()) == ".asf") {
            only = it->path().string();
            ++count;
        }
    }
    return count == 1 ? only : std::string();
}

parse_result read_mocap_file(const std::string& path, motion& out, const mocap_file_options& options) {
    const std::string e = lower_extension(path);
    if (e == ".bvh") return read_bvh_file(path, out);
    if (e == ".amc") {
        const std::string asf = options.asf_path.empty() ? find_asf_for(path) : options.asf_path;
        if (asf.empty()) {
            parse_result r;
            r.status = parse_status::io_error;
            r.source = path;
            r.message = "no ASF skeleton found beside this AMC file; pass the skeleton with --asf SKEL.asf";
            return r;
        }
        asf_skeleton skel;
        parse_result r = read_asf_file(asf, skel);
        if (!r) return r;
        amc_options ao;
        ao.frame_time = options.amc_frame_time;
        return read_amc_file(path, skel, out, ao);
    }
    parse_result r;
    r.status = parse_status::io_error;
    r.source = path;
    r.message = "not a motion-capture file this build reads (expected .bvh, or .amc with its .asf)";
    return r;
}

std::vector<std::string> expand_mocap_paths(const std::vector<std::string>& inputs) {
    std::vector<std::string> out;
    for (const std::string& in : inputs) {
        std::error_code ec;
        if (fs::is_directory(in, ec)) {
            std::vector<std::string> found;
            for (fs::recursive_directory_iterator it(in, ec), end; !ec && it != end; it.increment(ec))
                if (it->is_regular_file() && is_mocap_file_name(it->path().string())) found.push_back(it->path().string());
            std::sort(found.begin(), found.end());
            out.insert(out.end(), found.begin(), found.end());
        } else {
            out.push_back(in);
        }
    }
    return out;
}

} // namespace silo::io
