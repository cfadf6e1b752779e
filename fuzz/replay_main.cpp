// replay_main - run a fuzz harness over files, without libFuzzer.
//
//     fuzz_bvh [FILE|DIR]...
//
// Every argument is a file or a directory (searched recursively, in sorted
// order); each file is passed once to LLVMFuzzerTestOneInput.  This is how the
// harnesses build with any compiler and run their seed corpora as ordinary
// CTest/Meson tests, and how a crashing input kept by libFuzzer is replayed
// under a debugger.  Exit status: 0 when every input ran, 1 when an argument
// does not exist or no input was found, 2 on usage errors; a harness that
// finds a violated property aborts (the file is named on stderr first).
#include <algorithm>
#include <csignal>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>
#include <vector>

#include <unistd.h>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

const char* current_input = nullptr;

extern "C" void report_input(int sig) {
    if (current_input) {
        const char prefix[] = "replay: crashed on input ";
        (void)!::write(2, prefix, sizeof prefix - 1);
        (void)!::write(2, current_input, std::strlen(current_input));
        (void)!::write(2, "\n", 1);
    }
    std::signal(sig, SIG_DFL);
    std::raise(sig);
}

} // namespace

int main(int argc, char** argv) {
    namespace fs = std::filesystem;
    if (argc < 2) {
        std::fprintf(stderr, "usage: %s FILE|DIR...\n", argv[0]);
        return 2;
    }
    std::vector<fs::path> inputs;
    for (int i = 1; i < argc; ++i) {
        const fs::path p = argv[i];
        std::error_code ec;
        if (fs::is_directory(p, ec)) {
            std::vector<fs::path> found;
            for (const auto& e : fs::recursive_directory_iterator(p, ec))
                if (e.is_regular_file()) found.push_back(e.path());
            std::sort(found.begin(), found.end());
            inputs.insert(inputs.end(), found.begin(), found.end());
        } else if (fs::is_regular_file(p, ec)) {
            inputs.push_back(p);
        } else {
            std::fprintf(stderr, "replay: %s: no such file or directory\n", argv[i]);
            return 1;
        }
    }
    if (inputs.empty()) {
        std::fprintf(stderr, "replay: no input files found\n");
        return 1;
    }
    std::signal(SIGABRT, report_input);
    std::signal(SIGSEGV, report_input);
    std::size_t bytes = 0;
    for (const fs::path& p : inputs) {
        std::ifstream in(p, std::ios::binary);
        if (!in) {
            std::fprintf(stderr, "replay: %s: cannot open\n", p.string().c_str());
            return 1;
        }
        const std::vector<char> buf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
        const std::string name = p.string();
        current_input = name.c_str();
        // A copy in its own allocation, so ASan sees reads past the end.
        std::vector<std::uint8_t> data(buf.begin(), buf.end());
        LLVMFuzzerTestOneInput(data.empty() ? nullptr : data.data(), data.size());
        current_input = nullptr;
        bytes += data.size();
    }
    std::printf("replay: %zu inputs (%zu bytes) ran without a failure\n", inputs.size(), bytes);
    return 0;
}
