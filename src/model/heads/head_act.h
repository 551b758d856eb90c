#pragma once
// vggt/heads/head_act.py on the host: activate_pose and the base activations used
// by the heads ("linear", "inv_log", "exp", "relu", "expp1").
#include <span>
#include <string>

namespace vge::model {

// One value through base_pose_act / activate_head's activations; throws on an unknown name.
float apply_activation(float x, const std::string& act);

// activate_pose on [.., 9]: T (3) with trans_act, quat (4) with quat_act, fov (2) with fl_act.
void activate_pose(std::span<float> pose_enc, const std::string& trans_act, const std::string& quat_act,
                   const std::string& fl_act);

}  // namespace vge::model
