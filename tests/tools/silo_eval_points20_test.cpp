// silo-eval against ../shared/tools/points20-rms.py, the metric's independent reference: the same
// tracks, the same truth (the synthetic foreign-body clips' points20.json), the same options, the
// same figures (per point and the mean over points, to the 0.01 px both print).  The definitions
// themselves (shift, mirror, root depth, unbiased) are checked on cases with known answers first,
// which need no shared data.
#include "support.hpp"

#include "silo/io/label_changes.hpp"
#include "silo/io/points_json.hpp"
#include "silo/io/points_rms.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

std::string tool(const char* name) { return "'" + (silo::test::tools_dir() / name).string() + "' "; }
std::string q(const fs::path& p) { return "'" + p.string() + "'"; }

const std::vector<std::string> names20 = {"head",    "neck",    "pelvis",  "chest",   "l_shoulder", "r_shoulder", "l_elbow",
                                          "r_elbow", "l_wrist", "r_wrist", "l_hand",  "r_hand",     "l_hip",      "r_hip",
                                          "l_knee",  "r_knee",  "l_ankle", "r_ankle", "l_toe",      "r_toe"};

// Per point (in the truth's order) and the mean over points: {horizontal, vertical, line of sight}.
struct figures {
    std::map<std::string, std::array<double, 3>> points;
    std::array<double, 3> mean{-1, -1, -1};
};

// points20-rms.py prints "NAME  H  V  L" per point and "RMS horizontal H vertical V line-of-sight L px (...)".
figures parse_script(const std::string& out) {
    figures f;
    std::istringstream in(out);
    std::string line;
    while (std::getline(in, line)) {
        if (std::sscanf(line.c_str(), "RMS horizontal %lf vertical %lf line-of-sight %lf", &f.mean[0], &f.mean[1], &f.mean[2]) == 3)
            continue;
        char name[64];
        std::array<double, 3> r{};
        if (std::sscanf(line.c_str(), "%63s %lf %lf %lf", name, &r[0], &r[1], &r[2]) == 4) f.points[name] = r;
    }
    return f;
}

// silo-eval prints "NAME  H  V  L" per point, then "points mean  H  V  L", "as labelled ...", "overall ...".
figures parse_eval(const std::string& out) {
    figures f;
    std::istringstream in(out);
    std::string line;
    while (std::getline(in, line)) {
        std::array<double, 3> r{};
        if (std::sscanf(line.c_str(), "points mean %lf %lf %lf", &r[0], &r[1], &r[2]) == 3) {
            f.mean = r;
            continue;
        }
        char name[64];
        if (std::sscanf(line.c_str(), "%63s %lf %lf %lf", name, &r[0], &r[1], &r[2]) == 4 && std::string(name) != "overall")
            f.points[name] = r;
    }
    return f;
}

// A track in silo's layout, written for the script and silo-eval to read.
void write_track(const fs::path& p, const std::vector<std::string>& names, const std::vector<std::vector<std::array<double, 3>>>& fr) {
    std::string s = "{\"names\": [";
    for (std::size_t k = 0; k < names.size(); ++k) s += (k ? ", \"" : "\"") + names[k] + "\"";
    s += "], \"frames\": [\n";
    char buf[128];
    for (std::size_t i = 0; i < fr.size(); ++i) {
        s += (i ? ",\n {\"index\": " : " {\"index\": ") + std::to_string(i) + ", \"points\": [";
        for (std::size_t k = 0; k < fr[i].size(); ++k) {
            std::snprintf(buf, sizeof buf, "%s[%.6f, %.6f, %.6f]", k ? ", " : "", fr[i][k][0], fr[i][k][1], fr[i][k][2]);
            s += buf;
        }
        s += "]}";
    }
    s += "\n]}\n";
    std::FILE* f = std::fopen(p.string().c_str(), "wb");
    REQUIRE(f);
    std::fwrite(s.data(), 1, s.size(), f);
    std::fclose(f);
}

silo::io::points_file make_file(const std::vector<std::string>& names, const std::vector<std::vector<std::array<double, 3>>>& fr) {
    silo::io::points_file f;
    f.names = names;
    for (std::size_t i = 0; i < fr.size(); ++i) f.frames[long(i)] = fr[i];
    return f;
}

std::string other_side(const std::string& n) {
    if (n.rfind("l_", 0) == 0) return "r_" + n.substr(2);
    if (n.rfind("r_", 0) == 0) return "l_" + n.substr(2);
    return n;
}

// ../shared/tools/NAME and the synthetic clips, with python3 to run it; false (said why) to skip.
bool reference_script(const std::string& name, fs::path& script, fs::path& clips) {
    const fs::path shared = silo::test::shared_dir();
    if (shared.empty()) {
        MESSAGE(silo::test::no_shared_message());
        return false;
    }
    script = shared / "tools" / name;
    clips = shared / "data" / "synth-foreign";
    if (!fs::exists(script) || !fs::is_directory(clips)) {
        MESSAGE("../shared has no tools/" << name << " or data/synth-foreign: skipping the comparison with it");
        return false;
    }
    if (silo::test::run_command("python3 -c 'import json, math, argparse'").exit_code != 0) {
        MESSAGE("python3 not found: skipping the comparison with " << name);
        return false;
    }
    return true;
}

} // namespace

TEST_CASE("points RMS: known answers for the shift, --unbiased, --root-depth and the mirrored labelling") {
    // A truth that walks: every point moves on its own curve.
    const std::size_t n = 40;
    std::vector<std::vector<std::array<double, 3>>> truth(n, std::vector<std::array<double, 3>>(20));
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t k = 0; k < 20; ++k)
            truth[i][k] = {100 + 3.0 * double(k) + 10 * std::sin(0.2 * double(i) + double(k)), 50 + 5.0 * double(k),
                           (k % 2 ? 8.0 : -8.0) * std::cos(0.3 * double(i))};
    const auto t = make_file(names20, truth);
    silo::io::points_rms_result r;
    std::string err;

    // A constant offset (2, -3) and any constant depth: RMS 2, 3 and 0; nothing left unbiased.
    auto tr = truth;
    for (auto& f : tr)
        for (auto& p : f) p = {p[0] + 2, p[1] - 3, p[2] + 17};
    REQUIRE(silo::io::score_points(make_file(names20, tr), t, {}, r, err));
    CHECK(r.frames == n);
    CHECK(!r.mirrored);
    CHECK(r.best.depth_shift == doctest::Approx(-17));
    for (const auto& p : r.best.per_point) {
        CHECK(p[0] == doctest::Approx(2));
        CHECK(p[1] == doctest::Approx(3));
        CHECK(p[2] == doctest::Approx(0).epsilon(1e-9));
    }
    silo::io::points_rms_options unbiased;
    unbiased.unbiased = true;
    REQUIRE(silo::io::score_points(make_file(names20, tr), t, unbiased, r, err));
    CHECK(r.best.mean_over_points[0] == doctest::Approx(0).epsilon(1e-9));
    CHECK(r.best.pooled[1] == doctest::Approx(0).epsilon(1e-9));

    // One point off by +-4 in alternate frames: its RMS is 4, the mean over points 4/20, pooled 4/sqrt(20).
    tr = truth;
    for (std::size_t i = 0; i < n; ++i) tr[i][7][0] += i % 2 ? 4.0 : -4.0;
    REQUIRE(silo::io::score_points(make_file(names20, tr), t, {}, r, err));
    CHECK(r.best.per_point[7][0] == doctest::Approx(4));
    CHECK(r.best.mean_over_points[0] == doctest::Approx(0.2));
    CHECK(r.best.pooled[0] == doctest::Approx(4 / std::sqrt(20.0)));

    // A depth drift of the whole figure (walking along the line of sight): root-relative depth removes it.
    tr = truth;
    for (std::size_t i = 0; i < n; ++i)
        for (auto& p : tr[i]) p[2] += 2.0 * double(i);
    REQUIRE(silo::io::score_points(make_file(names20, tr), t, {}, r, err));
    CHECK(r.best.mean_over_points[2] > 20);
    silo::io::points_rms_options root;
    root.root_depth = true;
    REQUIRE(silo::io::score_points(make_file(names20, tr), t, root, r, err));
    CHECK(r.best.mean_over_points[2] == doctest::Approx(0).epsilon(1e-9));

    // The clip's mirror image (left and right exchanged, depth negated) is the truth again under the
    // mirrored labelling, by either rule; as labelled it is not.
    tr = truth;
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t k = 0; k < 20; ++k) {
            std::size_t m = 0;
            while (names20[m] != other_side(names20[k])) ++m;
            tr[i][k] = {truth[i][m][0], truth[i][m][1], -truth[i][m][2]};
        }
    for (auto rule : {silo::io::points_labelling::automatic, silo::io::points_labelling::mirror}) {
        silo::io::points_rms_options o;
        o.labelling = rule;
        REQUIRE(silo::io::score_points(make_file(names20, tr), t, o, r, err));
        CHECK(r.mirrored);
        CHECK(r.best.pooled[0] == doctest::Approx(0).epsilon(1e-9));
        CHECK(r.best.pooled[2] == doctest::Approx(0).epsilon(1e-9));
        CHECK(r.as_labelled.pooled[0] > 1);
    }
    silo::io::points_rms_options never;
    never.labelling = silo::io::points_labelling::as_labelled;
    REQUIRE(silo::io::score_points(make_file(names20, tr), t, never, r, err));
    CHECK(!r.mirrored);
    CHECK(r.best.pooled[0] > 1);

    // Points are matched by name: a track listing them in another order scores the same.
    std::vector<std::string> reversed(names20.rbegin(), names20.rend());
    auto rev = truth;
    for (auto& f : rev) f = std::vector<std::array<double, 3>>(f.rbegin(), f.rend());
    REQUIRE(silo::io::score_points(make_file(reversed, rev), t, {}, r, err));
    CHECK(r.best.pooled[0] == doctest::Approx(0).epsilon(1e-9));
    // ... and a track that lacks one is refused, naming it.
    auto lacking = names20;
    lacking[3] = "sternum";
    CHECK(!silo::io::score_points(make_file(lacking, truth), t, {}, r, err));
    CHECK(err.find("chest") != std::string::npos);
}

TEST_CASE("silo-eval reads the synthetic clips' points20.json and agrees with points20-rms.py to 0.01 px") {
    fs::path script, clips;
    if (!reference_script("points20-rms.py", script, clips)) return;
    const fs::path dir = silo::test::fresh_temp_dir("eval-points20");
    std::size_t compared = 0;
    auto compare = [&](const fs::path& track, const fs::path& truth, const std::string& options) {
        INFO(track.filename().string() << " against " << truth.parent_path().filename().string() << " [" << options << "]");
        const auto py = silo::test::run_command("python3 " + q(script) + " " + q(track) + " " + q(truth) + " " + options);
        REQUIRE_MESSAGE(py.exit_code == 0, py.output);
        // The script's "no --mirror" is silo-eval's --as-labelled (silo-eval's default mirror rule is its own).
        const std::string eval_options = options.find("--mirror") == std::string::npos ? options + " --as-labelled" : options;
        const auto ev = silo::test::run_command(tool("silo-eval") + q(track) + " " + q(truth) + " " + eval_options);
        REQUIRE_MESSAGE(ev.exit_code == 0, ev.output);
        const figures a = parse_script(py.output), b = parse_eval(ev.output);
        REQUIRE(a.points.size() == 20);
        REQUIRE(b.points.size() == 20);
        for (int axis = 0; axis < 3; ++axis) {
            CHECK(a.mean[std::size_t(axis)] > 0); // a real track, not a copy of the truth
            CHECK(std::abs(a.mean[std::size_t(axis)] - b.mean[std::size_t(axis)]) <= 0.0100001);
            for (const auto& [name, r] : a.points) {
                REQUIRE(b.points.count(name));
                CHECK(std::abs(r[std::size_t(axis)] - b.points.at(name)[std::size_t(axis)]) <= 0.0100001);
            }
        }
        ++compared;
    };
    // Real tracks (tests/data/points20): every option, each on and off.  About 0.6 s of CPU per
    // comparison (python3's start and the script's loops), 9 in all.
    const fs::path stored = silo::test::data_dir() / "points20";
    compare(stored / "walk-16_15-heavy.json", clips / "walk-16_15-heavy" / "points20.json", "");
    compare(stored / "walk-16_15-heavy.json", clips / "walk-16_15-heavy" / "points20.json", "--mirror --root-depth --unbiased");
    compare(stored / "hop-131_03-az45.json", clips / "hop-131_03-az45" / "points20.json", "--root-depth");
    compare(stored / "hop-131_03-az45.json", clips / "hop-131_03-az45" / "points20.json", "--mirror --unbiased");
    // Every clip with a made-up track: the truth's mirror image with a bias per point, a wobble, a
    // depth drift and the legs swapped in a third of the frames (so the mirror rule has work to do).
    for (const auto& e : fs::directory_iterator(clips)) {
        const fs::path truth = e.path() / "points20.json";
        if (!fs::exists(truth)) continue;
        silo::io::points_file t;
        REQUIRE(silo::io::read_points_json(truth.string(), t));
        REQUIRE(t.names.size() == 20);
        std::vector<std::vector<std::array<double, 3>>> tr;
        for (const auto& [idx, pts] : t.frames) {
            const double i = double(idx);
            std::vector<std::array<double, 3>> f(20);
            for (std::size_t k = 0; k < 20; ++k) {
                std::string from = other_side(t.names[k]);
                if (long(idx) % 3 == 0 && (from.find("knee") != std::string::npos || from.find("ankle") != std::string::npos))
                    from = other_side(from);
                std::size_t m = 0;
                while (t.names[m] != from) ++m;
                f[k] = {pts[m][0] + 0.5 * double(k % 5) + std::sin(0.7 * i + double(k)), pts[m][1] - 0.3 * double(k % 7),
                        -pts[m][2] + 0.05 * i + 2 * std::cos(0.4 * i)};
            }
            tr.push_back(f);
        }
        const fs::path track = dir / (e.path().filename().string() + ".json");
        write_track(track, t.names, tr);
        compare(track, truth, "--mirror --root-depth");
    }
    CHECK(compared >= 9);
    fs::remove_all(dir);
}

// Left/right label changes (silo/io/label_changes.hpp) against ../shared/tools/swaps.py, the reference
// definition: known answers first, then the same figures as the script on real and made-up tracks.
namespace {
struct limb_counts {
    long legs = -1, legs_pct = -1, arms = -1, arms_pct = -1;
};
// Both print "legs N changes, P% frames off the majority (same); arms N changes, P% ...".
limb_counts parse_label_line(const std::string& out) {
    limb_counts c;
    const auto at = out.find("legs ");
    if (at == std::string::npos) return c;
    std::sscanf(out.c_str() + at, "legs %ld changes, %ld%% frames off the majority (%*[a-z]); arms %ld changes, %ld%%", &c.legs,
                &c.legs_pct, &c.arms, &c.arms_pct);
    return c;
}
} // namespace

TEST_CASE("label changes: known answers (a swapped stretch, undecided frames, the majority)") {
    const std::size_t n = 30;
    // A truth whose feet and hands are far apart left to right (every point decided).
    std::vector<std::vector<std::array<double, 3>>> truth(n, std::vector<std::array<double, 3>>(20));
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t k = 0; k < 20; ++k) {
            const bool left = names20[k].rfind("l_", 0) == 0, right = names20[k].rfind("r_", 0) == 0;
            truth[i][k] = {200.0 + (left ? -30.0 : right ? 30.0 : 0.0) + double(i), 50.0 + 5.0 * double(k), 0.0};
        }
    const silo::io::points_file t = make_file(names20, truth);
    silo::io::label_change_result r;
    std::string err;
    REQUIRE(silo::io::count_label_changes(t, t, {}, r, err));
    CHECK(r.frames == n);
    CHECK(r.legs.changes == 0);
    CHECK(r.arms.changes == 0);
    CHECK(r.legs.off_majority == 0);
    // The legs exchanged in frames 10..19: two changes, a third of the frames off; the arms untouched.
    auto tr = truth;
    for (std::size_t i = 10; i < 20; ++i)
        for (std::size_t k = 0; k < 20; ++k)
            if (names20[k].find("knee") != std::string::npos || names20[k].find("ankle") != std::string::npos ||
                names20[k].find("toe") != std::string::npos) {
                std::size_t m = 0;
                while (names20[m] != other_side(names20[k])) ++m;
                tr[i][k] = truth[i][m];
            }
    REQUIRE(silo::io::count_label_changes(make_file(names20, tr), t, {}, r, err));
    CHECK(r.legs.changes == 2);
    CHECK(r.legs.off_majority == 10);
    CHECK(r.legs.off_majority_share() == doctest::Approx(1.0 / 3.0));
    CHECK(!r.legs.majority_swapped);
    CHECK(r.arms.changes == 0);
    // Frames where both labellings are within 3 px a point keep the last label: legs together in
    // frames 10..19 (both feet at the midline) are undecided, so no change is counted.
    tr = truth;
    for (std::size_t i = 10; i < 20; ++i)
        for (std::size_t k = 0; k < 20; ++k)
            if (names20[k].find("ankle") != std::string::npos || names20[k].find("knee") != std::string::npos ||
                names20[k].find("toe") != std::string::npos)
                tr[i][k][0] = 200.0 + double(i);
    REQUIRE(silo::io::count_label_changes(make_file(names20, tr), t, {}, r, err));
    CHECK(r.legs.changes == 0);
    CHECK(r.legs.decided == n);
    // A file without the limb points is refused, naming the point.
    auto lacking = names20;
    lacking[16] = "l_heel";
    CHECK(!silo::io::count_label_changes(make_file(lacking, truth), t, {}, r, err));
    CHECK(err.find("l_ankle") != std::string::npos);
}

TEST_CASE("silo-eval's label changes equal swaps.py's on real and made-up tracks") {
    fs::path script, clips;
    if (!reference_script("swaps.py", script, clips)) return;
    const fs::path dir = silo::test::fresh_temp_dir("eval-swaps");
    std::size_t compared = 0, with_changes = 0;
    auto compare = [&](const fs::path& track, const fs::path& truth) {
        INFO(track.filename().string() << " against " << truth.parent_path().filename().string());
        const auto py = silo::test::run_command("python3 " + q(script) + " " + q(track) + " " + q(truth));
        REQUIRE_MESSAGE(py.exit_code == 0, py.output);
        const auto ev = silo::test::run_command(tool("silo-eval") + q(track) + " " + q(truth) + " --mirror");
        REQUIRE_MESSAGE(ev.exit_code == 0, ev.output);
        const limb_counts a = parse_label_line(py.output), b = parse_label_line(ev.output.substr(ev.output.find("label changes:")));
        REQUIRE(a.legs >= 0);
        CHECK(a.legs == b.legs);
        CHECK(a.legs_pct == b.legs_pct);
        CHECK(a.arms == b.arms);
        CHECK(a.arms_pct == b.arms_pct);
        with_changes += a.legs + a.arms > 0;
        ++compared;
    };
    const fs::path stored = silo::test::data_dir() / "points20";
    compare(stored / "walk-16_15-heavy.json", clips / "walk-16_15-heavy" / "points20.json");
    compare(stored / "hop-131_03-az45.json", clips / "hop-131_03-az45" / "points20.json");
    // Every clip: the truth with noise, the legs exchanged in one stretch and the arms in another.
    for (const auto& e : fs::directory_iterator(clips)) {
        const fs::path truth = e.path() / "points20.json";
        if (!fs::exists(truth)) continue;
        silo::io::points_file t;
        REQUIRE(silo::io::read_points_json(truth.string(), t));
        std::vector<std::vector<std::array<double, 3>>> tr;
        const long n = long(t.frames.size());
        for (const auto& [idx, pts] : t.frames) {
            std::vector<std::array<double, 3>> f(t.names.size());
            for (std::size_t k = 0; k < t.names.size(); ++k) {
                const std::string& nm = t.names[k];
                const bool leg = nm.find("knee") != std::string::npos || nm.find("ankle") != std::string::npos || nm.find("toe") != std::string::npos;
                const bool arm = nm.find("wrist") != std::string::npos || nm.find("elbow") != std::string::npos || nm.find("hand") != std::string::npos;
                std::string from = nm;
                if ((leg && idx >= n / 4 && idx < n / 2) || (arm && idx >= n / 3 && idx < n / 3 + 7)) from = other_side(nm);
                std::size_t m = 0;
                while (t.names[m] != from) ++m;
                f[k] = {pts[m][0] + 1.5 * std::sin(0.9 * double(idx) + double(k)), pts[m][1] + std::cos(1.3 * double(idx)), pts[m][2]};
            }
            tr.push_back(f);
        }
        const fs::path track = dir / (e.path().filename().string() + ".json");
        write_track(track, t.names, tr);
        compare(track, truth);
    }
    CHECK(compared >= 7);
    CHECK(with_changes >= 5);
    fs::remove_all(dir);
}
