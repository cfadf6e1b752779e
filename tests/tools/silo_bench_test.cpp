// silo-bench, run as a user runs it: a quick scan stage on tiny inputs gives parseable JSON
// with the fields the BENCHMARKS.md figures come from.
#include "support.hpp"

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

namespace fs = std::filesystem;

namespace {

silo::test::run_result run_bench(const std::string& args, bool with_stderr = false) {
    std::string cmd = "'" + (silo::test::tools_dir() / "silo-bench").string() + "' " + args;
    if (!with_stderr) cmd += " 2>/dev/null"; // run_command joins stderr; keep stdout pure JSON
    return silo::test::run_command(cmd);
}

bool have_tool() { return fs::exists(silo::test::tools_dir() / "silo-bench"); }

} // namespace

TEST_CASE("bench: silo-bench --quick --stage scan --json reports the scan and the bandwidth it is measured against") {
    if (!have_tool()) {
        MESSAGE("silo-bench not built: skipping");
        return;
    }
    const auto r = run_bench("--quick --stage scan,refine,track --max-views 2000 --json");
    REQUIRE_MESSAGE(r.exit_code == 0, r.output);
    const auto j = nlohmann::json::parse(r.output, nullptr, false);
    REQUIRE_MESSAGE(!j.is_discarded(), r.output);
    CHECK(j["tool"] == "silo-bench");
    CHECK(j["quick"] == true);
    CHECK(j["machine"]["scan_isa"].is_string());
    CHECK(j["peak_rss_bytes"].get<double>() > 0);
    REQUIRE(j["stages"].is_array());
    REQUIRE(j["stages"].size() == 3); // only the stages asked for, in table order
    const auto& scan = j["stages"][0];
    CHECK(scan["name"] == "scan");
    CHECK(scan["status"] == "ok");
    const auto& m = scan["metrics"];
    for (const char* key : {"views_per_s", "bytes_per_s", "fraction_of_read_bandwidth", "read_bytes_per_s",
                            "portable_views_per_s", "dispatch_views_per_s", "two_pass_views_per_s"}) {
        CAPTURE(key);
        REQUIRE(m.contains(key));
        CHECK(m[key].get<double>() > 0);
        CHECK(scan["units"].contains(key));
    }
    CHECK(m["bytes_per_s"].get<double>() == doctest::Approx(m["views_per_s"].get<double>() * 248).epsilon(1e-4));
    const auto& table = scan["table"];
    CHECK(table["columns"][0] == "views");
    REQUIRE(table["rows"].size() == 1);
    CHECK(table["rows"][0][0].get<double>() == 2000);
    // refine and threads, like track, need a library and say so.
    CHECK(j["stages"][2]["name"] == "refine");
    CHECK(j["stages"][2]["status"] == "skipped");
    CHECK(j["stages"][2]["note"].get<std::string>().find("--library") != std::string::npos);
    // A stage that needs a library says so instead of failing.
    CHECK(j["stages"][1]["name"] == "track");
    CHECK(j["stages"][1]["status"] == "skipped");
    CHECK(j["stages"][1]["note"].get<std::string>().find("--library") != std::string::npos);
}

TEST_CASE("bench: silo-bench refuses an unknown stage and lists the stages") {
    if (!have_tool()) {
        MESSAGE("silo-bench not built: skipping");
        return;
    }
    const auto bad = run_bench("--stage nosuch", true);
    CHECK(bad.exit_code == 2);
    CHECK(bad.output.find("unknown stage 'nosuch'") != std::string::npos);
    const auto list = run_bench("--list");
    CHECK(list.exit_code == 0);
    for (const char* s : {"bandwidth", "segment", "distance", "describe", "scan", "viterbi", "smooth", "restricted", "track", "refine"})
        CHECK(list.output.find(s) != std::string::npos);
}
