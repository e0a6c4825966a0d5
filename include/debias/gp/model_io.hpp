#pragma once
// Fitted GP models in an HDF5 store file, so `apply` predicts without refitting.
#include <filesystem>
#include <string>

#include "debias/gp/model.hpp"
#include "debias/io/store.hpp"

namespace debias::gp {

/// Writes `model` into group `group` (e.g. "models/fold03/z") of a store being written.
/// Layout (all in standardized units, matrices row-major [rows x cols]):
///   basis [k x D], weights [k], V [k x k], log_length [D], x_mean [D], x_scale [D];
///   attributes method, log_sf, log_sn, y_mean, y_scale, objective, n_train, format = 1.
void save_model(io::H5Store& store, const std::string& group, const GpModel& model);

/// Reads a model written by save_model. Throws debias::InputError naming the file and group
/// when either is missing or a member has the wrong shape.
GpModel load_model(const io::H5Store& store, const std::string& group);
GpModel load_model(const std::filesystem::path& path, const std::string& group);

}  // namespace debias::gp
