// BVH reader + forward kinematics against an independent loader.
//
// ../shared/data/mocap/reference/<family>/<trial>.json holds world positions of
// every joint and end site computed by three.js's BVHLoader (cross-checked with
// Assimp).  Every reference file present is checked: every joint, every stored
// frame, within 1e-3 file units, and the root-OFFSET rule the reader detects
// must be the one the reference used.
#include "support.hpp"

#include "silo/io/bvh.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <filesystem>
#include <vector>

namespace fs = std::filesystem;

TEST_CASE("bvh: forward kinematics matches the three.js reference on every shared file") {
    const fs::path shared = silo::test::shared_dir();
    if (shared.empty()) {
        MESSAGE(silo::test::no_shared_message());
        return;
    }
    const fs::path ref_root = shared / "data" / "mocap" / "reference";
    std::vector<fs::path> refs;
    for (const auto& e : fs::recursive_directory_iterator(ref_root))
        if (e.path().extension() == ".json") refs.push_back(e.path());
    std::sort(refs.begin(), refs.end());
    REQUIRE(refs.size() >= 1);

    for (const fs::path& ref_path : refs) {
        const auto ref = nlohmann::json::parse(silo::test::read_text(ref_path));
        const fs::path bvh_path = shared / "data" / "mocap" / ref["source"].get<std::string>();
        CAPTURE(bvh_path.string());
        silo::io::motion m;
        const auto r = silo::io::read_bvh_file(bvh_path.string(), m);
        REQUIRE_MESSAGE(r.ok(), r.description());

        CHECK(m.frame_count == ref["num_frames"].get<std::size_t>());
        CHECK(m.frame_time == doctest::Approx(ref["frame_time"].get<double>()).epsilon(1e-12));
        const std::string expected_rule = ref["root_offset"];
        CHECK((m.root_rule == silo::io::root_offset_rule::ignore ? "ignore" : "add") == expected_rule);

        const auto& names = ref["joints"];
        const auto& parents = ref["parents"];
        REQUIRE(names.size() == m.joints.size());
        for (std::size_t j = 0; j < m.joints.size(); ++j) {
            CHECK(m.joints[j].name == names[j].get<std::string>());
            CHECK(m.joints[j].parent == parents[j].get<int>());
        }

        const auto& indices = ref["frame_indices"];
        const auto& frames = ref["frames"];
        REQUIRE(indices.size() == frames.size());
        std::vector<Eigen::Isometry3d> world(m.joints.size());
        std::vector<Eigen::Vector3d> pos(m.joints.size());
        double worst = 0;
        for (std::size_t k = 0; k < indices.size(); ++k) {
            const std::size_t f = indices[k];
            REQUIRE(f < m.frame_count);
            silo::io::joint_positions(m, f, pos, world);
            const auto& fr = frames[k];
            for (std::size_t j = 0; j < m.joints.size(); ++j) {
                const Eigen::Vector3d p(fr[j][0].get<double>(), fr[j][1].get<double>(), fr[j][2].get<double>());
                worst = std::max(worst, (p - pos[j]).cwiseAbs().maxCoeff());
            }
        }
        MESSAGE(ref_path.parent_path().filename().string() << "/" << ref_path.filename().string()
                                                            << ": max |FK - reference| = " << worst << " over "
                                                            << indices.size() << " frames x " << m.joints.size()
                                                            << " joints");
        CHECK(worst < 1e-3);
    }
}
