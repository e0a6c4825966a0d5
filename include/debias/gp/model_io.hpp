#pragma once
// Fitted GP models on disk (HDF5), so `apply` predicts without refitting.
#include <filesystem>
#include <string>

#include "debias/gp/model.hpp"

namespace debias::gp {

/// Writes `model` into group `group` (e.g. "/models/fold03/z") of the HDF5 file `path`, creating
/// the file and intermediate groups when missing and replacing an existing group of that name.
/// Layout (all in standardized units, matrices row-major [rows x cols]):
///   basis [k x D], weights [k], V [k x k], log_length [D], x_mean [D], x_scale [D];
///   attributes method, log_sf, log_sn, y_mean, y_scale, objective, n_train, format = 1.
void save_model(const std::filesystem::path& path, const std::string& group, const GpModel& model);

/// Reads a model written by save_model. Throws debias::InputError naming the file and group
/// when either is missing or a member has the wrong shape.
GpModel load_model(const std::filesystem::path& path, const std::string& group);

}  // namespace debias::gp
