#pragma once
// The sources of the dataset kinds read from files other than the KITTI layout (dataset.cpp
// holds the KITTI and simulated ones).
#include <memory>

#include "debias/io/tum.hpp"
#include "debias/pipeline/dataset.hpp"

namespace debias::pipeline {

std::shared_ptr<SequenceSource> open_folder_sequence(const DatasetSpec& spec, const FolderSequenceSpec& seq);
std::shared_ptr<SequenceSource> open_bag_sequence(const DatasetSpec& spec, const BagSequenceSpec& seq);

/// Ground truth T_w_velo at `times` from a KITTI (one pose a frame of `frames`, as given) or TUM
/// (by time, moved so that frame 0 is the identity, as in KITTI's) file, in the frame `Tr` maps
/// the sensor into. InputError naming the file and frame when it does not cover the frames.
geometry::Trajectory read_ground_truth(const fs::path& file, const std::vector<double>& times, std::size_t frames,
                                       const geometry::Mat4& Tr, const std::string& where);
/// The same from stamped poses (a bag's pose topic).
geometry::Trajectory ground_truth_at_times(const io::StampedTrajectory& poses, const std::vector<double>& times,
                                           const geometry::Mat4& Tr, const std::string& where);

}  // namespace debias::pipeline
