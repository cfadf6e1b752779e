// Forward kinematics of silo::io::motion (see motion.hpp for the conventions).
#include "silo/io/motion.hpp"

#include <cmath>
#include <numbers>

namespace silo::io {

Eigen::Matrix3d rotation_from_channels(std::span<const channel_type> channels, std::span<const double> values) {
    Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
    constexpr double deg = std::numbers::pi / 180.0;
    for (std::size_t i = 0; i < channels.size() && i < values.size(); ++i) {
        if (!is_rotation(channels[i])) continue;
        const int a = channel_axis(channels[i]);
        r = r * Eigen::AngleAxisd(values[i] * deg, Eigen::Vector3d::Unit(a)).toRotationMatrix();
    }
    return r;
}

void forward_kinematics(const motion& m, std::size_t f, std::span<Eigen::Isometry3d> world) {
    const std::span<const double> row = m.frame(f);
    constexpr double deg = std::numbers::pi / 180.0;
    for (std::size_t j = 0; j < m.joints.size(); ++j) {
        const joint& jt = m.joints[j];
        Eigen::Vector3d t = jt.offset;
        if (jt.parent < 0 && m.root_rule == root_offset_rule::ignore) {
            bool has_position = false;
            for (channel_type c : jt.channels) has_position |= !is_rotation(c);
            if (has_position) t.setZero();
        }
        Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
        for (std::size_t c = 0; c < jt.channels.size(); ++c) {
            const double v = row[static_cast<std::size_t>(jt.first_channel) + c];
            const channel_type ch = jt.channels[c];
            const int a = channel_axis(ch);
            if (is_rotation(ch))
                r = r * Eigen::AngleAxisd(v * deg, Eigen::Vector3d::Unit(a)).toRotationMatrix();
            else
                t[a] += v;
        }
        Eigen::Isometry3d local = Eigen::Isometry3d::Identity();
        local.translation() = t;
        local.linear() = jt.axis * r * jt.axis.transpose();
        world[j] = jt.parent < 0 ? local : world[static_cast<std::size_t>(jt.parent)] * local;
    }
}

void joint_positions(const motion& m, std::size_t f, std::span<Eigen::Vector3d> positions,
                     std::span<Eigen::Isometry3d> scratch) {
    forward_kinematics(m, f, scratch);
    for (std::size_t j = 0; j < m.joints.size(); ++j) positions[j] = scratch[j].translation();
}

std::vector<Eigen::Vector3d> joint_positions(const motion& m, std::size_t f) {
    std::vector<Eigen::Isometry3d> world(m.joints.size());
    std::vector<Eigen::Vector3d> out(m.joints.size());
    joint_positions(m, f, out, world);
    return out;
}

} // namespace silo::io
