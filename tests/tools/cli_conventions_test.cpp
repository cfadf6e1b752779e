// The command-line conventions every tool shares (tools/common/cli_options.hpp), run as a user
// runs the tools: -h/--help anywhere, usage errors with exit 2 and the tool's own wording, the
// last of a repeated option counting, "--name=value", options after the inputs.
#include "support.hpp"

#include <filesystem>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

std::string tool(const char* name) { return "'" + (silo::test::tools_dir() / name).string() + "' "; }
std::string q(const fs::path& p) { return "'" + p.string() + "'"; }
bool have_tools() { return fs::exists(silo::test::tools_dir() / "silo-synth-y4m"); }

} // namespace

TEST_CASE("tools: -h and --help anywhere print the tool's own help and exit 0") {
    if (!have_tools()) {
        MESSAGE("tools not built: skipping");
        return;
    }
    for (const std::string t : {"silo-segment", "silo-eval", "silo-gltf", "silo-pack", "silo-render", "silo-mocap", "silo-bench",
                                "silo-stream", "silo-synth-y4m"}) {
        CAPTURE(t);
        // silo-mocap reads its command first ("silo-mocap x --help" is an unknown command); after
        // it, -h and --help are read as anywhere else.
        const std::string command = t == "silo-mocap" ? "info " : "";
        for (const std::string& args : std::vector<std::string>{"--help", "-h", command + "--frobnicate --help", command + "x --help"}) {
            CAPTURE(args);
            const auto r = silo::test::run_command(tool(t.c_str()) + args);
            CHECK(r.exit_code == 0);
            CHECK(r.output.find(t + " - ") == 0);
        }
    }
}

TEST_CASE("tools: usage errors exit 2 with the tool's own message") {
    if (!have_tools()) return;
    struct usage_case {
        std::string tool, args, says;
    };
    const usage_case cases[] = {
        {"silo-render", "walk.amc -o", "silo-render: -o needs DIR\nTry 'silo-render --help'.\n"},
        {"silo-render", "walk.amc -o out --output=", "silo-render: -o needs DIR\n"},
        {"silo-segment", "frames/ -o", "silo-segment: option -o needs a value\n"},
        {"silo-segment", "frames/ -qo", "silo-segment: option -o needs a value\n"},
        {"silo-segment", "frames/ -o out --samples 1", "option --samples: '1' is not a count 2..64\n"},
        {"silo-stream", "-l x.silo --hits 65", "silo-stream: --hits needs 1..64\n"},
        {"silo-stream", "-l x.silo --hits", "silo-stream: --hits needs 1..64\n"},
        {"silo-pack", "a.bvh --frobnicate", "silo-pack: unknown option '--frobnicate'\n"},
        {"silo-bench", "--frobnicate", "silo-bench: unknown argument '--frobnicate'\n"},
        {"silo-synth-y4m", "stray", "silo-synth-y4m: unknown argument 'stray'\n"},
        // Options are read in order: the first bad value is the one reported.
        {"silo-render", "walk.amc -o out --every 0 --frames 0", "--every needs 1..1000\n"},
        {"silo-render", "walk.amc -o out --frames 0 --every 0", "--frames needs N >= 1\n"},
        {"silo-gltf", "a.bvh b.bvh -o x.glb", "more than one input file ('a.bvh' and 'b.bvh')"},
    };
    for (const usage_case& u : cases) {
        CAPTURE(u.tool);
        CAPTURE(u.args);
        const auto r = silo::test::run_command(tool(u.tool.c_str()) + u.args);
        CHECK(r.exit_code == 2);
        CHECK_MESSAGE(r.output.find(u.says) != std::string::npos, r.output);
    }
}

TEST_CASE("tools: the last of a repeated option counts; --name=value; options after the inputs") {
    if (!have_tools()) return;
    auto r = silo::test::run_command(tool("silo-synth-y4m") + "--describe --fps 10 --seconds 2 --fps=30");
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    CHECK(r.output.find("\"fps\": 30, \"frames\": 60,") != std::string::npos);
    r = silo::test::run_command(tool("silo-synth-y4m") + "--size=64x48 --describe --size 96x64");
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    CHECK(r.output.find("{\"width\": 96, \"height\": 64,") == 0);
    // An option's value is the next argument, whatever it looks like.
    const fs::path dir = silo::test::fresh_temp_dir("cli-conventions");
    const fs::path amc = silo::test::source_dir() / "data/eval/mocap/asf-amc/16/16_15.amc";
    r = silo::test::run_command(tool("silo-render") + "--frames 1 --azimuth -30 " + q(amc) + " --quiet -o " + q(dir / "o"));
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    CHECK(silo::test::read_text(dir / "o" / "truth.json").find("\"azimuth_deg\": -30,") != std::string::npos);
    fs::remove_all(dir);
}
