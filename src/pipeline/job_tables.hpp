#pragma once
// The field tables of a job file: one per configuration struct (field_table.hpp), and the enum
// spellings they read and write.
#include "debias/pipeline/job.hpp"
#include "field_table.hpp"

namespace debias::pipeline {

/// The whole job file, top level first.
const fields::FieldTable<Job>& job_table();

using correction::dof_names;
const fields::Names<InputWindow>& input_window_names();
const fields::Names<ConstantModel>& constant_model_names();

}  // namespace debias::pipeline
