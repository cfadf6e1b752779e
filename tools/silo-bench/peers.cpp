// silo-bench's OpenCV peers: bench/opencv_peers.py run on the segment stage's frames and the
// distance stage's mask, its figures attached to those stages.
#include "bench.hpp"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include <unistd.h>

namespace silo::bench {

namespace {

std::string shell_quote(const std::string& s) {
    std::string q = "'";
    for (char ch : s) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
    return q + "'";
}

// The peers script: beside the checkout's bench/ when run from the repository root, or
// relative to this executable (<build>/tools/silo-bench -> <source>/bench is unknown, so
// SILO_BENCH_PEERS may name it).
std::string find_peers_script() {
    namespace fs = std::filesystem;
    std::error_code ec;
    if (const char* e = std::getenv("SILO_BENCH_PEERS"); e && *e) return e;
    for (const char* p : {"bench/opencv_peers.py", "../bench/opencv_peers.py", "../../bench/opencv_peers.py"})
        if (fs::is_regular_file(p, ec)) return p;
    return {};
}

// Crude reads of "key": number from the script's one-line JSON.
bool json_number(const std::string& s, const std::string& key, double& out) {
    const std::size_t at = s.find("\"" + key + "\":");
    if (at == std::string::npos) return false;
    out = std::strtod(s.c_str() + at + key.size() + 3, nullptr);
    return true;
}

} // namespace

peers_result run_peers(context& c) {
    peers_result p;
    const std::string script = find_peers_script();
    if (script.empty()) {
        p.note = "bench/opencv_peers.py not found (run from the repository root or set SILO_BENCH_PEERS)";
        return p;
    }
    namespace fs = std::filesystem;
    std::error_code ec;
    const fs::path dir = fs::temp_directory_path() / ("silo-bench-" + std::to_string(::getpid()));
    fs::create_directories(dir, ec);
    {
        std::ofstream f(dir / "frames.rgb", std::ios::binary);
        for (const auto& fr : c.frames) f.write(reinterpret_cast<const char*>(fr.data()), std::streamsize(fr.size()));
        std::ofstream m(dir / "mask.u8", std::ios::binary);
        m.write(reinterpret_cast<const char*>(c.dt_mask.data()), std::streamsize(c.dt_mask.size()));
    }
    // Debian's python3-opencv belongs to Debian's own interpreter; a python3 found first on PATH
    // (pyenv, a venv) may not see it, so Debian's is the fallback.
    std::vector<std::string> pythons;
    if (!c.opt.python.empty()) pythons.push_back(c.opt.python);
    else if (const char* e = std::getenv("SILO_PYTHON"); e && *e) pythons.push_back(e);
    else pythons = {"python3", "/usr/bin/python3"};
    std::string last;
    for (const std::string& py : pythons) {
        const std::string cmd = shell_quote(py) + " " + shell_quote(script) + " --frames " + shell_quote((dir / "frames.rgb").string()) +
                                " --mask " + shell_quote((dir / "mask.u8").string()) + " --width 320 --height 240 --count " +
                                std::to_string(c.frames.size()) + " --repeat " + (c.opt.quick ? "1" : "3") + " 2>/dev/null";
        std::string out;
        if (std::FILE* pipe = ::popen(cmd.c_str(), "r")) {
            char buf[4096];
            std::size_t k;
            while ((k = std::fread(buf, 1, sizeof buf, pipe)) > 0) out.append(buf, k);
            ::pclose(pipe);
        }
        if (json_number(out, "mog2_fps", p.mog2_fps) && json_number(out, "distance_transform_per_s", p.dt_per_s)) {
            json_number(out, "distance_transform_mask5_per_s", p.dt5_per_s);
            const std::size_t v = out.find("\"opencv\": \"");
            if (v != std::string::npos) p.version = out.substr(v + 11, out.find('"', v + 11) - v - 11);
            p.ok = true;
            p.note = "OpenCV " + p.version + " through " + py + " " + script + ", one thread, same frames and mask";
            break;
        }
        const std::size_t e = out.find("\"error\": \"");
        last = e != std::string::npos ? out.substr(e + 10, out.find('"', e + 10) - e - 10) : py + ": no result";
    }
    fs::remove_all(dir, ec);
    if (!p.ok) p.note = "OpenCV peers skipped: " + last + " (scripts/install-deps.sh --with-bench-peers)";
    return p;
}

} // namespace silo::bench
