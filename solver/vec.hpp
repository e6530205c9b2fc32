#pragma once
// Small vector and quaternion aliases used throughout the engine. Eigen's fixed-size types keep
// the arithmetic inlined; all quantities are SI (m, m/s, rad/s, N, N m).
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace plantdem::dem {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Quat = Eigen::Quaterniond;

}  // namespace plantdem::dem
