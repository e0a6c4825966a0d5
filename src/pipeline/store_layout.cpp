#include "store_layout.hpp"

namespace debias::pipeline {

io::RowMatrixXf keypoints_to_matrix(const cloud::KeypointCloud& cloud) {
  io::RowMatrixXf m(static_cast<Eigen::Index>(cloud.points.size()), kKeypointColumns);
  for (std::size_t i = 0; i < cloud.points.size(); ++i) {
    const auto& k = cloud.points[i];
    const auto r = static_cast<Eigen::Index>(i);
    m.row(r) << k.position.x(), k.position.y(), k.position.z(), k.normal.x(), k.normal.y(), k.normal.z(), k.planarity,
        k.normalized_intensity, k.time, static_cast<float>(k.flags),
        k.laser == cloud::kUnknownLaser ? -1.0F : static_cast<float>(k.laser);
  }
  return m;
}

cloud::KeypointCloud keypoints_from_matrix(const io::RowMatrixXf& m) {
  cloud::KeypointCloud cloud;
  cloud.points.resize(static_cast<std::size_t>(m.rows()));
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    auto& k = cloud.points[static_cast<std::size_t>(r)];
    k.position = m.row(r).segment<3>(0).transpose();
    k.normal = m.row(r).segment<3>(3).transpose();
    k.planarity = m(r, 6);
    k.normalized_intensity = m(r, 7);
    k.time = m(r, 8);
    k.flags = static_cast<std::uint8_t>(m(r, 9));
    if (m.cols() > 10 && m(r, 10) >= 0.0F) k.laser = static_cast<std::uint16_t>(m(r, 10));
  }
  return cloud;
}

cloud::KeypointCloud read_keypoints(const io::H5Store& extract, std::size_t frame) {
  const std::string path = frame_path(kExtract + "/keypoints", frame);
  cloud::KeypointCloud kp = keypoints_from_matrix(extract.read_matrix_f(path));
  kp.has_times = extract.has_attribute(path, "has_times") && extract.int_attribute(path, "has_times") == 1;
  return kp;
}

}  // namespace debias::pipeline
