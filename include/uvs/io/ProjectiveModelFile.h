#pragma once
/// \file ProjectiveModelFile.h
/// The calibrated projective kinematic model (uvs/projective/ProjectiveKinematics.h) as a JSON document,
/// format "uvs-projective-model-1": the joint operators at q = 0 (row-major 4x4 each), the two rig cameras
/// P and P_right (row-major 3x4), and the markers' projective reconstruction at q = 0 (4 numbers each).
/// Written by `uvs projective calibrate` (model.json), read by `uvs projective servo --model` and by a
/// user's program that servoes a real arm with it.

#include <nlohmann/json.hpp>

#include <filesystem>
#include <string>

#include "uvs/projective/ProjectiveKinematics.h"

namespace uvs::io {

nlohmann::json projectiveModelToJson(const projective::ProjectiveModel& model);
/// \throws InputError "<source>: <key>: <problem>" for a malformed document.
projective::ProjectiveModel projectiveModelFromJson(const nlohmann::json& doc, const std::string& source);
/// Reads a model file (JSON or YAML). \throws InputError (missing file, syntax, malformed model).
projective::ProjectiveModel loadProjectiveModel(const std::filesystem::path& file);

}  // namespace uvs::io
